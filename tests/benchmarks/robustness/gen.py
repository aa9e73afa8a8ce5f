#!/usr/bin/python3
"""Generate ~40 varied solid parts with gmsh.model.occ.

Writes $MEDMESH_SWEEP_DIR/parts/<name>.<ext> and $MEDMESH_SWEEP_DIR/parts.json (default folder
/tmp/medmesh-sweep) with, per file:
kind, expected volume (occ.getMass before writing; for STL the enclosed volume
of the written triangles too), bounding-box diagonal, solid count, and a
re-import check (the file read back by gmsh/OCC: number of volumes and mass).
"""
import json
import math
import os
import sys

import gmsh
import numpy as np

WORK = os.environ.get("MEDMESH_SWEEP_DIR", "/tmp/medmesh-sweep")
OUT = os.path.join(WORK, "parts")
PARTS_JSON = os.path.join(WORK, "parts.json")
os.makedirs(OUT, exist_ok=True)
occ = None


# ---------------------------------------------------------------- helpers
def poly_face(pts, z=0.0):
    """Planar face from a closed polygon of (x, y) points at height z."""
    p = [occ.addPoint(x, y, z) for x, y in pts]
    lines = [occ.addLine(p[i], p[(i + 1) % len(p)]) for i in range(len(p))]
    loop = occ.addCurveLoop(lines)
    return occ.addPlaneSurface([loop])


def poly_face_xz(pts):
    """Planar face in the XZ plane (x = radius, z = axial) for revolving."""
    p = [occ.addPoint(x, 0, z) for x, z in pts]
    lines = [occ.addLine(p[i], p[(i + 1) % len(p)]) for i in range(len(p))]
    loop = occ.addCurveLoop(lines)
    return occ.addPlaneSurface([loop])


def extrude_face(s, dz):
    out = occ.extrude([(2, s)], 0, 0, dz)
    return [t for d, t in out if d == 3]


def revolve_face(s, angle=2 * math.pi):
    out = occ.revolve([(2, s)], 0, 0, 0, 0, 0, 1, angle)
    return [t for d, t in out if d == 3]


def cut(a, b):
    out, _ = occ.cut([(3, t) for t in a], [(3, t) for t in b])
    return [t for d, t in out if d == 3]


def fuse(a, b):
    out, _ = occ.fuse([(3, t) for t in a], [(3, t) for t in b])
    return [t for d, t in out if d == 3]


def curves_of(vol):
    occ.synchronize()
    c = gmsh.model.getBoundary([(3, vol)], combined=False, oriented=False, recursive=False)
    faces = [t for d, t in c]
    edges = set()
    for f in faces:
        for d, t in gmsh.model.getBoundary([(2, f)], combined=False, oriented=False):
            edges.add(abs(t))
    return sorted(edges)


def box_edges(vol, pred):
    """Edges of vol whose bounding box satisfies pred(xmin,ymin,zmin,xmax,ymax,zmax)."""
    res = []
    for e in curves_of(vol):
        bb = gmsh.model.getBoundingBox(1, e)
        if pred(*bb):
            res.append(e)
    return res


# ---------------------------------------------------------------- parts
def flanged_shaft():
    s = poly_face_xz([(0, 0), (30, 0), (30, 8), (12, 8), (12, 60), (8, 60), (8, 90), (0, 90)])
    return revolve_face(s)


def pulley_groove():
    # hub bore 6, rim radius 40, V groove depth 8 in the middle of a 20 wide rim
    s = poly_face_xz([(6, 0), (40, 0), (40, 6), (32, 10), (40, 14), (40, 20), (6, 20)])
    return revolve_face(s)


def fillet_block():
    v = occ.addBox(0, 0, 0, 60, 40, 30)
    e = curves_of(v)
    # several radii: vertical edges 6, top edges 3, bottom edges keep sharp
    ev = [c for c in e if abs(gmsh.model.getBoundingBox(1, c)[5] - gmsh.model.getBoundingBox(1, c)[2]) > 1]
    et = [c for c in e if c not in ev and gmsh.model.getBoundingBox(1, c)[2] > 29]
    out = occ.fillet([v], ev + et, [6.0] * len(ev) + [3.0] * len(et), True)
    return [t for d, t in out if d == 3]


def chamfer_block():
    v = occ.addBox(0, 0, 0, 50, 50, 20)
    occ.synchronize()
    faces = [t for d, t in gmsh.model.getBoundary([(3, v)], oriented=False)]
    top = [f for f in faces if gmsh.model.getBoundingBox(2, f)[2] > 19.9][0]
    etop = [abs(t) for d, t in gmsh.model.getBoundary([(2, top)], oriented=False)]
    dist = [2.0, 4.0, 2.0, 4.0]
    out = occ.chamfer([v], etop, [top] * 4, dist, True)
    return [t for d, t in out if d == 3]


def fillet_varied_radii_bracket():
    # a block with a step; fillet the reflex step edge (concave) and convex edges with different radii
    a = occ.addBox(0, 0, 0, 80, 40, 10)
    b = occ.addBox(0, 0, 10, 20, 40, 40)
    v = fuse([a], [b])[0]
    occ.synchronize()
    # concave edge at x=20, z=10 along y
    conc = box_edges(v, lambda x0, y0, z0, x1, y1, z1: abs(x0 - 20) < 1e-3 and abs(x1 - 20) < 1e-3 and abs(z0 - 10) < 1e-3 and abs(z1 - 10) < 1e-3)
    # convex top edge of the upright x=20,z=50
    conv = box_edges(v, lambda x0, y0, z0, x1, y1, z1: abs(x0 - 20) < 1e-3 and abs(x1 - 20) < 1e-3 and abs(z0 - 50) < 1e-3)
    # convex end edge x=80,z=10
    conv2 = box_edges(v, lambda x0, y0, z0, x1, y1, z1: abs(x0 - 80) < 1e-3 and abs(x1 - 80) < 1e-3 and abs(z0 - 10) < 1e-3)
    out = occ.fillet([v], conc + conv + conv2, [5.0] * len(conc) + [8.0] * len(conv) + [3.0] * len(conv2), True)
    return [t for d, t in out if d == 3]


def hollow_box_shell():
    a = occ.addBox(0, 0, 0, 60, 40, 30)
    b = occ.addBox(3, 3, 3, 54, 34, 24)
    return cut([a], [b])


def open_box_tray():
    a = occ.addBox(0, 0, 0, 60, 40, 20)
    b = occ.addBox(2, 2, 2, 56, 36, 20)
    return cut([a], [b])


def tube():
    a = occ.addCylinder(0, 0, 0, 0, 0, 100, 20)
    b = occ.addCylinder(0, 0, 0, 0, 0, 100, 17)
    return cut([a], [b])


def u_channel():
    s = poly_face([(0, 0), (50, 0), (50, 40), (45, 40), (45, 5), (5, 5), (5, 40), (0, 40)])
    return extrude_face(s, 200)


def i_beam():
    s = poly_face([(0, 0), (60, 0), (60, 8), (34, 8), (34, 92), (60, 92), (60, 100),
                   (0, 100), (0, 92), (26, 92), (26, 8), (0, 8)])
    return extrude_face(s, 300)


def wedge():
    return [occ.addWedge(0, 0, 0, 60, 30, 40)]


def wedge_ltx():
    return [occ.addWedge(0, 0, 0, 60, 30, 40, -1, 20)]


def slotted_plate():
    p = occ.addBox(0, 0, 0, 120, 60, 6)
    tools = []
    for cx in (30, 90):
        # slot 30 long, 8 wide, round ends
        r = occ.addBox(cx - 15, 26, -1, 30, 8, 8)
        c1 = occ.addCylinder(cx - 15, 30, -1, 0, 0, 8, 4)
        c2 = occ.addCylinder(cx + 15, 30, -1, 0, 0, 8, 4)
        tools += [r, c1, c2]
    return cut([p], tools)


def countersunk_plate():
    p = occ.addBox(0, 0, 0, 100, 60, 10)
    tools = []
    for cx, cy in ((20, 20), (80, 20), (20, 40), (80, 40)):
        tools.append(occ.addCylinder(cx, cy, -1, 0, 0, 12, 3))
        # countersink: cone from r=3 at z=7 to r=6 at z=10 (90 degree), extended upward
        tools.append(occ.addCone(cx, cy, 7, 0, 0, 4, 3, 7))
    return cut([p], tools)


def odd_angle_plates():
    a = occ.addBox(-40, -20, 0, 80, 40, 5)
    b = occ.addBox(-30, -3, 0, 60, 6, 50)
    occ.rotate([(3, b)], 0, 0, 0, 1, 0, 0, math.radians(23))
    c = occ.addBox(-3, -25, 0, 6, 50, 45)
    occ.rotate([(3, c)], 0, 0, 0, 0, 1, 0, math.radians(-37))
    d = occ.addBox(-35, -2, 0, 70, 4, 35)
    occ.rotate([(3, d)], 0, 0, 0, 0, 0, 1, math.radians(61))
    occ.rotate([(3, d)], 0, 0, 0, 1, 1, 0, math.radians(15))
    return fuse([a], [b, c, d])


def thin_fin():
    # base block 100 x 20 x 10, fin 100 long, 2 thick (1/50 of length), 40 high
    a = occ.addBox(0, 0, 0, 100, 20, 10)
    b = occ.addBox(0, 9, 10, 100, 2, 40)
    return fuse([a], [b])


def thin_fin_alone():
    # a free-standing thin plate: 100 x 2 x 40
    return [occ.addBox(0, 0, 0, 100, 2, 40)]


def loft_circle_square():
    # circle as 4 arcs whose ends line up with the square's corners
    pc = occ.addPoint(0, 0, 0)
    q = [occ.addPoint(20 * math.cos(a), 20 * math.sin(a), 0) for a in (-3 * math.pi / 4, -math.pi / 4, math.pi / 4, 3 * math.pi / 4)]
    arcs = [occ.addCircleArc(q[i], pc, q[(i + 1) % 4]) for i in range(4)]
    w1 = occ.addCurveLoop(arcs)
    p = [occ.addPoint(x, y, 60) for x, y in ((-15, -15), (15, -15), (15, 15), (-15, 15))]
    l = [occ.addLine(p[i], p[(i + 1) % 4]) for i in range(4)]
    w2 = occ.addCurveLoop(l)
    out = occ.addThruSections([w1, w2], -1, True, False)
    return [t for d, t in out if d == 3]


def loft_three_ellipses():
    ws = []
    for z, rx, ry, rot in ((0, 30, 15, 0), (40, 18, 18, 0), (80, 25, 10, 0.6)):
        e = occ.addEllipse(0, 0, z, rx, ry)
        if rot:
            occ.rotate([(1, e)], 0, 0, z, 0, 0, 1, rot)
        ws.append(occ.addCurveLoop([e]))
    out = occ.addThruSections(ws, -1, True, False)
    return [t for d, t in out if d == 3]


def ruled_frustum():
    ws = []
    for z, a in ((0, 25), (40, 10)):
        p = [occ.addPoint(x, y, z) for x, y in ((-a, -a), (a, -a), (a, a), (-a, a))]
        l = [occ.addLine(p[i], p[(i + 1) % 4]) for i in range(4)]
        ws.append(occ.addCurveLoop(l))
    out = occ.addThruSections(ws, -1, True, True)
    return [t for d, t in out if d == 3]


def swept_pipe_bend():
    # circle of radius 5 swept along a line + 90-degree arc + line
    p0 = occ.addPoint(0, 0, 0)
    p1 = occ.addPoint(0, 0, 40)
    pc = occ.addPoint(30, 0, 40)
    p2 = occ.addPoint(30, 0, 70)
    p3 = occ.addPoint(80, 0, 70)
    l1 = occ.addLine(p0, p1)
    a = occ.addCircleArc(p1, pc, p2)
    l2 = occ.addLine(p2, p3)
    w = occ.addWire([l1, a, l2])
    c = occ.addCircle(0, 0, 0, 5)
    cl = occ.addCurveLoop([c])
    s = occ.addPlaneSurface([cl])
    out = occ.addPipe([(2, s)], w)
    return [t for d, t in out if d == 3]


def swept_rect_spline():
    pts = [occ.addPoint(x, y, z) for x, y, z in ((0, 0, 0), (20, 10, 30), (40, -10, 60), (60, 0, 90))]
    sp = occ.addBSpline(pts)
    w = occ.addWire([sp])
    s = occ.addRectangle(-6, -3, 0, 12, 6)
    out = occ.addPipe([(2, s)], w)  # default trihedron (the Frenet one twists and self-intersects here)
    return [t for d, t in out if d == 3]


def d_cut_cylinder():
    a = occ.addCylinder(0, 0, 0, 0, 0, 60, 15)
    b = occ.addBox(10, -20, -1, 20, 40, 62)
    return cut([a], [b])


def keyed_shaft():
    a = occ.addCylinder(0, 0, 0, 0, 0, 120, 12)
    b = occ.addBox(-2.5, 9, 20, 5, 5, 40)
    return cut([a], [b])


def spoked_wheel():
    rim = cut([occ.addCylinder(0, 0, 0, 0, 0, 15, 60)], [occ.addCylinder(0, 0, -1, 0, 0, 17, 52)])
    hub = cut([occ.addCylinder(0, 0, 0, 0, 0, 15, 14)], [occ.addCylinder(0, 0, -1, 0, 0, 17, 6)])
    spokes = []
    for k in range(5):
        s = occ.addBox(12, -3, 3, 42, 6, 9)
        occ.rotate([(3, s)], 0, 0, 0, 0, 0, 1, 2 * math.pi * k / 5)
        spokes.append(s)
    return fuse(rim, hub + spokes)


def two_disjoint():
    a = occ.addBox(0, 0, 0, 30, 20, 10)
    b = occ.addCylinder(60, 10, 0, 0, 0, 25, 8)
    return [a, b]


def _bracket_scaled(f):
    a = occ.addBox(0, 0, 0, 80, 50, 8)
    b = occ.addBox(0, 0, 8, 8, 50, 50)
    v = fuse([a], [b])
    v = cut(v, [occ.addCylinder(40, 25, -1, 0, 0, 10, 6), occ.addCylinder(-1, 25, 35, 10, 0, 0, 5)])
    occ.dilate([(3, t) for t in v], 0, 0, 0, f, f, f)
    return v


def bracket_scale_1():
    return _bracket_scaled(1.0)


def bracket_scale_1e_3():
    return _bracket_scaled(1e-3)


def bracket_scale_1e3():
    return _bracket_scaled(1e3)


def tiny_hole():
    # 100 x 60 x 10 plate, hole diameter 0.5 (0.5% of the length)
    p = occ.addBox(0, 0, 0, 100, 60, 10)
    return cut([p], [occ.addCylinder(50, 30, -1, 0, 0, 12, 0.25)])


def tiny_boss():
    # 0.5%-sized cylindrical pin on a block
    p = occ.addBox(0, 0, 0, 100, 60, 10)
    return fuse([p], [occ.addCylinder(50, 30, 10, 0, 0, 0.5, 0.25)])


def hex_nut():
    r = 15
    pts = [(r * math.cos(k * math.pi / 3), r * math.sin(k * math.pi / 3)) for k in range(6)]
    s = poly_face(pts)
    v = extrude_face(s, 12)
    return cut(v, [occ.addCylinder(0, 0, -1, 0, 0, 14, 7)])


def star_prism():
    pts = []
    for k in range(10):
        rr = 40 if k % 2 == 0 else 16
        a = k * math.pi / 5
        pts.append((rr * math.cos(a), rr * math.sin(a)))
    return extrude_face(poly_face(pts), 15)


def gear():
    n = 16
    pts = []
    for k in range(n):
        a0 = 2 * math.pi * k / n
        da = 2 * math.pi / n
        for frac, rr in ((0.0, 30), (0.25, 30), (0.35, 36), (0.65, 36), (0.75, 30)):
            a = a0 + frac * da
            pts.append((rr * math.cos(a), rr * math.sin(a)))
    v = extrude_face(poly_face(pts), 10)
    return cut(v, [occ.addCylinder(0, 0, -1, 0, 0, 12, 8)])


def staircase():
    pts = [(0, 0), (100, 0), (100, 20), (80, 20), (80, 40), (60, 40), (60, 60), (40, 60),
           (40, 80), (20, 80), (20, 100), (0, 100)]
    s = poly_face(pts)
    out = occ.extrude([(2, s)], 0, 0, 30)
    v = [t for d, t in out if d == 3]
    occ.rotate([(3, t) for t in v], 0, 0, 0, 1, 0, 0, math.pi / 2)
    return v


def cross_plus():
    s = poly_face([(-10, -40), (10, -40), (10, -10), (40, -10), (40, 10), (10, 10),
                   (10, 40), (-10, 40), (-10, 10), (-40, 10), (-40, -10), (-10, -10)])
    return extrude_face(s, 20)


def tube_cross_hole():
    a = occ.addCylinder(0, 0, 0, 0, 0, 80, 15)
    b = occ.addCylinder(0, 0, -1, 0, 0, 82, 10)
    c = occ.addCylinder(-20, 0, 40, 40, 0, 0, 4)
    return cut([a], [b, c])


def dovetail():
    s = poly_face([(0, 0), (60, 0), (60, 10), (45, 10), (50, 25), (10, 25), (15, 10), (0, 10)])
    return extrude_face(s, 100)


def blind_pocket_block():
    a = occ.addBox(0, 0, 0, 80, 60, 30)
    b = occ.addBox(15, 15, 10, 50, 30, 21)
    v = cut([a], [b])
    return v


def revolve_270():
    s = poly_face_xz([(10, 0), (30, 0), (30, 15), (10, 15)])
    return revolve_face(s, math.radians(270))


def thin_cup():
    s = poly_face_xz([(0, 0), (30, 0), (30, 50), (29, 50), (29, 1), (0, 1)])
    return revolve_face(s)


def steinmetz():
    a = occ.addCylinder(-40, 0, 0, 80, 0, 0, 20)
    b = occ.addCylinder(0, -40, 0, 0, 80, 0, 20)
    out, _ = occ.intersect([(3, a)], [(3, b)])
    return [t for d, t in out if d == 3]


def dimpled_block():
    a = occ.addBox(0, 0, 0, 60, 60, 20)
    tools = [occ.addSphere(x, y, 20, 6) for x in (15, 45) for y in (15, 45)]
    return cut([a], tools)


def ellipsoid():
    s = occ.addSphere(0, 0, 0, 10)
    occ.dilate([(3, s)], 0, 0, 0, 4, 2, 1)
    return [s]


def helical_spring_coarse():
    # circle swept along a helix approximated by a B-spline, 2 turns
    R, pitch, turns, n = 20, 12, 2, 48
    pts = []
    for i in range(n + 1):
        t = 2 * math.pi * turns * i / n
        pts.append(occ.addPoint(R * math.cos(t), R * math.sin(t), pitch * t / (2 * math.pi)))
    sp = occ.addSpline(pts)
    w = occ.addWire([sp])
    # profile circle at the start point, normal to the tangent
    tan = np.array([0.0, R * 2 * math.pi / 1.0, pitch])
    tan /= np.linalg.norm(tan)
    c = occ.addCircle(R, 0, 0, 3)
    occ.rotate([(1, c)], R, 0, 0, 1, 0, 0, math.atan2(-tan[1], tan[2]))
    cl = occ.addCurveLoop([c])
    s = occ.addPlaneSurface([cl])
    out = occ.addPipe([(2, s)], w, "Frenet")
    return [t for d, t in out if d == 3]


def chamfered_hex_bar():
    r = 12
    pts = [(r * math.cos(k * math.pi / 3 + math.pi / 6), r * math.sin(k * math.pi / 3 + math.pi / 6)) for k in range(6)]
    v = extrude_face(poly_face(pts), 50)[0]
    occ.synchronize()
    faces = [t for d, t in gmsh.model.getBoundary([(3, v)], oriented=False)]
    top = [f for f in faces if gmsh.model.getBoundingBox(2, f)[2] > 49.9][0]
    et = [abs(t) for d, t in gmsh.model.getBoundary([(2, top)], oriented=False)]
    out = occ.chamfer([v], et, [top] * len(et), [1.5] * len(et), True)
    return [t for d, t in out if d == 3]


def boss_fillet_flange():
    # round flange disk with a central boss, filleted at the junction
    a = occ.addCylinder(0, 0, 0, 0, 0, 8, 40)
    b = occ.addCylinder(0, 0, 8, 0, 0, 30, 12)
    v = fuse([a], [b])[0]
    conc = box_edges(v, lambda x0, y0, z0, x1, y1, z1: abs(z0 - 8) < 1e-3 and abs(z1 - 8) < 1e-3 and x1 - x0 < 30)
    out = occ.fillet([v], conc, [4.0] * len(conc), True)
    v = [t for d, t in out if d == 3]
    tools = [occ.addCylinder(30 * math.cos(k * math.pi / 2), 30 * math.sin(k * math.pi / 2), -1, 0, 0, 10, 3) for k in range(4)]
    return cut(v, tools)


# name -> (function, kind, [formats])
PARTS = [
    ("flanged_shaft", flanged_shaft, "revolved profile", ["step", "stl"]),
    ("pulley_groove", pulley_groove, "revolved profile with V groove", ["step"]),
    ("fillet_block", fillet_block, "box, fillets r6/r3", ["step", "brep"]),
    ("chamfer_block", chamfer_block, "box, asymmetric chamfers", ["step"]),
    ("fillet_step_bracket", fillet_varied_radii_bracket, "stepped block, concave+convex fillets", ["step"]),
    ("hollow_box_shell", hollow_box_shell, "closed hollow box (inner void)", ["step"]),
    ("open_box_tray", open_box_tray, "open-top thin-walled tray", ["step"]),
    ("tube", tube, "tube, wall 3", ["step", "brep"]),
    ("u_channel", u_channel, "U-channel extrusion", ["step", "stl"]),
    ("i_beam", i_beam, "I-beam extrusion", ["step", "brep"]),
    ("wedge", wedge, "wedge (addWedge)", ["step"]),
    ("wedge_ltx", wedge_ltx, "wedge with top length (ltx)", ["step"]),
    ("slotted_plate", slotted_plate, "plate with two rounded slots", ["step"]),
    ("countersunk_plate", countersunk_plate, "plate, 4 countersunk holes", ["step"]),
    ("odd_angle_plates", odd_angle_plates, "union of plates at odd angles", ["step", "brep"]),
    ("thin_fin", thin_fin, "block with 1/50 fin", ["step"]),
    ("thin_fin_alone", thin_fin_alone, "free plate 100x2x40", ["step"]),
    ("loft_circle_square", loft_circle_square, "loft circle->square", ["step"]),
    ("loft_three_ellipses", loft_three_ellipses, "loft through 3 rotated ellipses", ["step"]),
    ("ruled_frustum", ruled_frustum, "ruled loft, square frustum", ["step"]),
    ("swept_pipe_bend", swept_pipe_bend, "circle swept along line-arc-line", ["step"]),
    ("swept_rect_spline", swept_rect_spline, "rectangle swept along 3D spline", ["step"]),
    ("d_cut_cylinder", d_cut_cylinder, "cylinder with flat cut", ["step"]),
    ("keyed_shaft", keyed_shaft, "shaft with keyway", ["step"]),
    ("spoked_wheel", spoked_wheel, "rim+hub+5 spokes", ["step", "stl"]),
    ("two_disjoint", two_disjoint, "two disjoint solids (box+cyl)", ["step", "brep"]),
    ("bracket_scale_1", bracket_scale_1, "angle bracket w/ holes, scale 1", ["step"]),
    ("bracket_scale_1e-3", bracket_scale_1e_3, "same bracket, scale 1e-3", ["step"]),
    ("bracket_scale_1e3", bracket_scale_1e3, "same bracket, scale 1e3", ["step"]),
    ("tiny_hole", tiny_hole, "plate with 0.5% hole", ["step"]),
    ("tiny_boss", tiny_boss, "block with 0.5% pin", ["step"]),
    ("hex_nut", hex_nut, "hexagonal nut", ["step"]),
    ("star_prism", star_prism, "10-point star extrusion", ["step"]),
    ("gear", gear, "16-tooth gear w/ bore", ["step"]),
    ("staircase", staircase, "staircase extrusion", ["step"]),
    ("cross_plus", cross_plus, "plus-shaped extrusion", ["step"]),
    ("tube_cross_hole", tube_cross_hole, "tube with cross hole", ["step"]),
    ("dovetail", dovetail, "dovetail extrusion", ["step"]),
    ("blind_pocket_block", blind_pocket_block, "block with blind pocket", ["step"]),
    ("revolve_270", revolve_270, "270-degree revolved ring sector", ["step"]),
    ("thin_cup", thin_cup, "revolved thin cup (wall 1)", ["step"]),
    ("steinmetz", steinmetz, "intersection of two cylinders", ["step"]),
    ("dimpled_block", dimpled_block, "block with 4 spherical dimples", ["step"]),
    ("ellipsoid", ellipsoid, "ellipsoid (dilated sphere)", ["step"]),
    ("helical_spring", helical_spring_coarse, "circle swept along 2-turn helix", ["step"]),
    ("chamfered_hex_bar", chamfered_hex_bar, "hex bar, chamfered end", ["step"]),
    ("boss_fillet_flange", boss_fillet_flange, "flange+boss, fillet, 4 holes", ["step"]),
]

EXT = {"step": "step", "brep": "brep", "iges": "igs", "stl": "stl"}


def stl_volume(path):
    """Enclosed volume of an ASCII/binary STL read with meshio."""
    import meshio
    m = meshio.read(path)
    tri = np.concatenate([c.data for c in m.cells if c.type == "triangle"])
    p = m.points[tri]
    return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)


def stl_manifold(path):
    """Edge-use histogram of the STL after merging equal points: {2: n} means closed manifold."""
    import collections
    import meshio
    m = meshio.read(path)
    t = m.cells_dict["triangle"]
    u, inv = np.unique(np.round(m.points, 9), axis=0, return_inverse=True)
    t2 = inv.reshape(-1)[t]
    E = collections.Counter()
    for a, b, c in t2:
        for e in ((a, b), (b, c), (c, a)):
            E[(min(e), max(e))] += 1
    return {str(k): v for k, v in collections.Counter(E.values()).items()}


def reimport(path, diag):
    """Read the file back with gmsh/OCC; also tet-mesh it with gmsh as a validity check."""
    gmsh.clear()
    gmsh.model.add("re")
    try:
        gmsh.model.occ.importShapes(path)
        gmsh.model.occ.synchronize()
        vols = gmsh.model.getEntities(3)
        mass = sum(gmsh.model.occ.getMass(3, t) for d, t in vols)
        r = {"volumes": len(vols), "mass": mass}
    except Exception as e:  # noqa
        return {"error": str(e)}
    try:
        gmsh.option.setNumber("Mesh.MeshSizeMax", diag / 15)
        gmsh.model.mesh.generate(3)
        r["gmsh_tet_mesh"] = "ok"
    except Exception as e:  # noqa
        r["gmsh_tet_mesh"] = "failed: " + str(e)[:200]
    gmsh.option.setNumber("Mesh.MeshSizeMax", 1e22)
    return r


def main():
    global occ
    only = set(sys.argv[1:])
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    occ = gmsh.model.occ
    db = {}
    for name, fn, kind, fmts in PARTS:
        if only and name not in only:
            continue
        for fmt in fmts:
            gmsh.clear()
            gmsh.model.add(name)
            try:
                vols = fn()
                occ.removeAllDuplicates() if False else None
                occ.synchronize()
            except Exception as e:
                print(f"FAILED {name}: {e}")
                break
            ents = gmsh.model.getEntities(3)
            vol = sum(occ.getMass(3, t) for d, t in ents)
            # tight bbox from the volumes
            bbs = np.array([gmsh.model.getBoundingBox(3, t) for d, t in ents])
            lo, hi = bbs[:, :3].min(0), bbs[:, 3:].max(0)
            diag = float(np.linalg.norm(hi - lo))
            fname = f"{name}.{EXT[fmt]}"
            path = os.path.join(OUT, fname)
            rec = {"name": name if fmt == "step" else f"{name}_{fmt}", "part": name, "kind": kind,
                   "format": fmt, "file": path, "solids": len(ents), "volume": vol,
                   "bbox": [lo.tolist(), hi.tolist()], "diagonal": diag}
            if fmt == "stl":
                # mesh a re-imported copy: meshing the freshly revolved model in place gave a
                # non-conforming seam (non-manifold STL) for flanged_shaft
                tmp = os.path.join(OUT, "_tmp.brep")
                gmsh.write(tmp)
                gmsh.clear()
                gmsh.model.add(name + "_stl")
                occ.importShapes(tmp)
                occ.synchronize()
                os.remove(tmp)
                gmsh.option.setNumber("Mesh.MeshSizeMax", diag / 40)
                gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 24)
                gmsh.model.mesh.generate(2)
                gmsh.write(path)
                rec["stl_volume"] = stl_volume(path)
                rec["stl_edge_use"] = stl_manifold(path)
                rec["expected_volume"] = rec["stl_volume"]
                gmsh.option.setNumber("Mesh.MeshSizeMax", 1e22)
                gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
            else:
                gmsh.write(path)
                rec["expected_volume"] = vol
                rec["reimport"] = reimport(path, diag)
            db[rec["name"]] = rec
            print(f"{rec['name']:28s} {fmt:5s} solids={len(ents)} V={vol:.6g} diag={diag:.6g} "
                  f"{rec.get('reimport', rec.get('stl_volume'))}")
    if only and os.path.exists(PARTS_JSON):
        old = json.load(open(PARTS_JSON))
        old.update(db)
        db = old
    json.dump(db, open(PARTS_JSON, "w"), indent=1)
    gmsh.finalize()
    print(len(db), "files")


if __name__ == "__main__":
    main()
