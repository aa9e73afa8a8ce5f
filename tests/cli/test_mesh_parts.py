"""Issue 5, item 10: `medmesh mesh` on generated parts and on every model of ../shared/models, every
output checked here independently of medmesh's own code (meshio, numpy and Gmsh's reader).

Generated parts (Gmsh OCC, written as STEP into the work folder): a plate, an L-bracket extrusion, a plate
with holes, a box with a boss, a T-junction of two plates (an extrusion of a T profile), a T-junction
whose upright plate is shorter than the base, an L of two plates of different thickness and width, a
plate with a square boss flush with its side, a plate with two crossing ribs, ribs crossing at 60
degrees, crossing ribs of two thicknesses, a rib from edge to edge crossed by another, a rib at 60
degrees ending inside the plate, a T of three plates (two ribs on a base, one ending on the other's side)
and a rib from the plate's edge ending inside it (none of the last eleven one extrusion). For each part and model, at size =
bounding-box diagonal / 25 (generated parts: a quarter of the smallest thickness, at least 2 layers):

* medmesh exits 0 and writes .msh (4.1), .vtu and .inp; meshio reads all three, with the same number of
  cells;
* no inverted element: every corner Jacobian of every hex, prism and pyramid and every tet volume > 0;
* conformal: every face of a cell is used by one or two cells; the faces used once are exactly the
  boundary facets (triangles and quads) of the .msh, each once;
* the cells' volume within 0.5% of OpenCASCADE's volume of the solid (Gmsh occ.getMass);
* every element of dimension 2 and 3 of the .msh is in a physical group (Gmsh's reader);
* the prismatic and plate-like parts come out all-hex (hex share of the volume 1), the one that is not
  yet at least 95% hex (the goal of issue 5 is 80%).

Prints one line per part (cells, hex share, volume error, min hex scaled Jacobian, seconds).
Usage: /usr/bin/python3 test_mesh_parts.py MEDMESH WORKDIR [MODELS_DIR]; exit 0 when everything holds.
"""
import glob
import json
import os
import subprocess
import sys
import time

import numpy as np

FACES = {  # local faces (meshio / VTK node order; wedge 0-1-2 bottom, 3-4-5 top)
    "tetra": [(0, 1, 2), (0, 1, 3), (1, 2, 3), (0, 2, 3)],
    "hexahedron": [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)],
    "wedge": [(0, 1, 2), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)],
    "pyramid": [(0, 1, 2, 3), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
}
CORNERS = {  # corner, then its three neighbours in right-handed order for a positive cell
    "hexahedron": [(0, 1, 3, 4), (1, 2, 0, 5), (2, 3, 1, 6), (3, 0, 2, 7), (4, 7, 5, 0), (5, 4, 6, 1),
                   (6, 5, 7, 2), (7, 6, 4, 3)],
    "wedge": [(0, 1, 2, 3), (1, 2, 0, 4), (2, 0, 1, 5), (3, 5, 4, 0), (4, 3, 5, 1), (5, 4, 3, 2)],
    "pyramid": [(0, 1, 3, 4), (1, 2, 0, 4), (2, 3, 1, 4), (3, 0, 2, 4)],
    "tetra": [(0, 1, 2, 3)],
}
TETS = {  # split into tets for the volume
    "tetra": [(0, 1, 2, 3)],
    "hexahedron": [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)],
    "wedge": [(0, 1, 2, 3), (1, 2, 3, 4), (2, 3, 4, 5)],
    "pyramid": [(0, 1, 2, 4), (0, 2, 3, 4)],
}

MAKE_PARTS = r'''
import math, sys, gmsh
out = sys.argv[1]
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
def part(name, build):
    gmsh.model.add(name)
    build()
    occ.synchronize()
    gmsh.write(out + "/" + name + ".step")
    gmsh.model.remove()
def extrude_profile(pts, w):
    p = [occ.addPoint(x, 0, z) for x, z in pts]
    l = [occ.addLine(p[i], p[(i + 1) % len(p)]) for i in range(len(p))]
    s = occ.addPlaneSurface([occ.addCurveLoop(l)])
    occ.extrude([(2, s)], 0, w, 0)
part("plate", lambda: occ.addBox(0, 0, 0, 6, 4, 0.5))
part("l_bracket", lambda: extrude_profile([(0, 0), (4, 0), (4, 0.5), (0.5, 0.5), (0.5, 3), (0, 3)], 2))
def plate_holes():
    b = occ.addBox(0, 0, 0, 8, 5, 0.6)
    occ.cut([(3, b)], [(3, occ.addCylinder(2, 2.5, -1, 0, 0, 3, 0.8)), (3, occ.addCylinder(5.5, 1.5, -1, 0, 0, 3, 0.5)),
                       (3, occ.addCylinder(6.5, 3.6, -1, 0, 0, 3, 0.6))])
part("plate_holes", plate_holes)
def box_boss():
    b = occ.addBox(0, 0, 0, 6, 4, 0.8)
    occ.fuse([(3, b)], [(3, occ.addCylinder(3, 2, 0.8, 0, 0, 1.2, 0.9))])
part("box_boss", box_boss)
part("t_junction", lambda: extrude_profile([(0, 0), (5, 0), (5, 0.5), (2.75, 0.5), (2.75, 3), (2.25, 3),
                                            (2.25, 0.5), (0, 0.5)], 3))
def t_short():
    b = occ.addBox(0, 0, 0, 6, 4, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(2.8, 1, 0.5, 0.4, 2, 2.5))])
part("t_short", t_short)
def l_two():  # an L of two plates of thicknesses 0.5 and 1 and widths 4 and 2.5 (not one extrusion)
    b = occ.addBox(0, 0, 0, 6, 4, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(0, 0, 0.5, 1, 2.5, 4))])
part("l_two", l_two)
def edge_boss():  # a square boss flush with the plate's side: a vertex pair on a source-side edge
    b = occ.addBox(0, 0, 0, 6, 4, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(0, 1.5, 0.5, 1.0, 1.0, 1.5))])
part("edge_boss", edge_boss)
def crossing_ribs():  # two ribs crossing on a plate
    b = occ.addBox(0, 0, 0, 6, 6, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(2.75, 0.5, 0.5, 0.5, 5, 2)), (3, occ.addBox(0.5, 2.75, 0.5, 5, 0.5, 2))])
part("crossing_ribs", crossing_ribs)
def rib(x0, y0, length, width, height, angle):  # a rib on the plate's top from (x0, y0), turned by angle (degrees)
    b = occ.addBox(0, -width / 2, 0.5, length, width, height)
    occ.rotate([(3, b)], 0, 0, 0, 0, 0, 1, math.radians(angle))
    occ.translate([(3, b)], x0, y0, 0)
    return (3, b)
def crossing_60():  # two ribs crossing at 60 degrees
    b = occ.addBox(0, 0, 0, 8, 6, 0.5)
    occ.fuse([(3, b)], [rib(1, 3, 6, 0.5, 2, 0), rib(4 - 2.5 * math.cos(math.radians(60)), 3 - 2.5 * math.sin(math.radians(60)), 5, 0.5, 2, 60)])
part("crossing_60", crossing_60)
def crossing_thick():  # crossing ribs of thickness 0.5 and 0.8
    b = occ.addBox(0, 0, 0, 6, 6, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(2.75, 0.5, 0.5, 0.5, 5, 2)), (3, occ.addBox(0.5, 2.6, 0.5, 5, 0.8, 2))])
part("crossing_thick", crossing_thick)
def crossing_edge():  # one rib runs from edge to edge of the plate, crossed by another
    b = occ.addBox(0, 0, 0, 6, 6, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(2.75, 0, 0.5, 0.5, 6, 2)), (3, occ.addBox(0.5, 2.75, 0.5, 5, 0.5, 2))])
part("crossing_edge", crossing_edge)
part("rib_60", lambda: occ.fuse([(3, occ.addBox(0, 0, 0, 6, 6, 0.5))], [rib(2, 1.2, 4, 0.5, 1.5, 60)]))  # ends inside
def t_ribs():  # a T of three plates: a base and two ribs, the stem ending on the bar's side
    b = occ.addBox(0, 0, 0, 6, 6, 0.5)
    occ.fuse([(3, b)], [(3, occ.addBox(0.5, 4.0, 0.5, 5, 0.5, 2)), (3, occ.addBox(2.75, 0.5, 0.5, 0.5, 3.5, 2))])
part("t_ribs", t_ribs)
part("rib_from_edge", lambda: occ.fuse([(3, occ.addBox(0, 0, 0, 6, 4, 0.5))], [(3, occ.addBox(0, 1.75, 0.5, 4, 0.5, 1.5))]))
def tube(x, y, z, dx, dy, dz, r_out, r_in):
    t = occ.addCylinder(x, y, z, dx, dy, dz, r_out)
    return occ.cut([(3, t)], [(3, occ.addCylinder(x, y, z, dx, dy, dz, r_in))])[0]
def bend(R, r_out, r_in, angle):
    t = occ.addTorus(0, 0, 0, R, r_out, -1, angle)
    return occ.cut([(3, t)], [(3, occ.addTorus(0, 0, 0, R, r_in, -1, angle))])[0]
part("pipe_bend", lambda: bend(4, 1, 0.85, math.radians(120)))  # a rotational sweep
def pipe_run():  # straight, 90-degree bend, straight: three sweeps cut at the bend's seams
    b = bend(4, 1, 0.85, math.pi / 2)
    occ.fuse(b, tube(4, 0, 0, 0, -3, 0, 1, 0.85) + tube(0, 4, 0, -2, 0, 0, 1, 0.85))
part("pipe_run", pipe_run)
gmsh.finalize()
'''
# All-hex: the extrusions (swept whole) and the plate-like parts (a box with a boss, the T with a short
# upright: thin plates isolated, junctions capped, every kernel swept).
# The L of two plates: its corner leaves a vertex part way along a strip's linking side, which the
# strip's layers take in two bands.
# The crossing ribs (also at 60 degrees and of two thicknesses), the T of three plates, the ribs ending
# inside the plate: the ribs' feet cuts in one plane are one face (coplanar_cuts.hpp), the crossing is
# capped on the plate and swept.
# A pipe bend: a rotational sweep; a pipe run: cut at the bend's smooth seams into three sweeps, stacked.
ALL_HEX = {"plate", "l_bracket", "plate_holes", "t_junction", "box_boss", "t_short", "l_two", "edge_boss",
           "crossing_ribs", "crossing_60", "crossing_thick", "rib_60", "t_ribs", "rib_from_edge", "pipe_bend", "pipe_run"}
# Thin-walled parts that are not all hex yet: at least this share of hex by volume (issue 5, item 12;
# goal 80%). A rib from edge to edge crossed by another: the crossing's foot with its piece of the
# plate stays a tet kernel (97.6%).
MOSTLY_HEX = {"crossing_edge": 0.95}
GENERATED = {"plate": 0.5, "l_bracket": 0.5, "plate_holes": 0.6, "box_boss": 0.8, "t_junction": 0.5, "t_short": 0.4,
             "l_two": 0.5, "edge_boss": 0.5, "crossing_ribs": 0.5, "crossing_60": 0.5, "crossing_thick": 0.5,
             "crossing_edge": 0.5, "rib_60": 0.5, "t_ribs": 0.5, "rib_from_edge": 0.5, "pipe_bend": 0.6,
             "pipe_run": 0.6}


def occ_volume_and_diagonal(path):
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.occ.importShapes(path)
    gmsh.model.occ.synchronize()
    vol = sum(gmsh.model.occ.getMass(3, t) for _, t in gmsh.model.getEntities(3))
    x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(-1, -1)
    gmsh.finalize()
    return vol, ((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2) ** 0.5


def physical_coverage(msh):
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(msh)
    tagged = set()
    for dim, tag in gmsh.model.getPhysicalGroups():
        for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            for tags in gmsh.model.mesh.getElements(dim, e)[1]:
                tagged.update(int(t) for t in tags)
    total = set()
    for dim in (2, 3):
        for tags in gmsh.model.mesh.getElements(dim)[1]:
            total.update(int(t) for t in tags)
    gmsh.finalize()
    return len(total - tagged), len(total)


def check_mesh(msh):
    """Independent checks of one .msh; returns (problems, figures)."""
    import meshio
    m = meshio.read(msh)
    P = np.asarray(m.points, dtype=float)
    problems, uses, volume, hex_volume, min_sj = [], {}, 0.0, 0.0, 1.0
    cells = 0
    for block in m.cells:
        t, c = block.type, np.asarray(block.data)
        if t not in FACES:
            continue
        cells += len(c)
        for k in CORNERS[t]:
            e = [P[c[:, k[j]]] - P[c[:, k[0]]] for j in (1, 2, 3)]
            d = np.einsum("ij,ij->i", e[0], np.cross(e[1], e[2]))
            if (d <= 0).any():
                problems.append("%d inverted %s corners" % (int((d <= 0).sum()), t))
            if t == "hexahedron":
                n = [np.linalg.norm(x, axis=1) for x in e]
                min_sj = min(min_sj, float((d / (n[0] * n[1] * n[2])).min()))
        v = sum(np.einsum("ij,ij->i", P[c[:, b]] - P[c[:, a]], np.cross(P[c[:, cc]] - P[c[:, a]], P[c[:, dd]] - P[c[:, a]]))
                for a, b, cc, dd in TETS[t]) / 6
        volume += float(v.sum())
        if t == "hexahedron":
            hex_volume += float(v.sum())
        for f in FACES[t]:
            for row in np.sort(c[:, list(f)], axis=1):
                key = tuple(row)
                uses[key] = uses.get(key, 0) + 1
    over = sum(1 for n in uses.values() if n > 2)
    if over:
        problems.append("%d faces used by more than two cells" % over)
    once = {k for k, n in uses.items() if n == 1}
    facets = {}
    for block in m.cells:
        if block.type in ("triangle", "quad"):
            for row in np.sort(np.asarray(block.data), axis=1):
                facets[tuple(row)] = facets.get(tuple(row), 0) + 1
    if any(n > 1 for n in facets.values()):
        problems.append("a boundary facet is given twice")
    if set(facets) != once:
        problems.append("%d cell faces used once are not boundary facets, %d facets are not such faces"
                        % (len(once - set(facets)), len(set(facets) - once)))
    return problems, {"cells": cells, "volume": volume, "hex_share": hex_volume / volume if volume > 0 else 0,
                      "min_hex_sj": min_sj if hex_volume > 0 else None}


def run_part(medmesh, work, path, size):
    name = os.path.splitext(os.path.basename(path))[0]
    base = os.path.join(work, name)
    t0 = time.perf_counter()
    r = subprocess.run([medmesh, "mesh", path, "--size", "%.6g" % size, "-o", base + ".msh", "--vtu", base + ".vtu",
                        "--inp", base + ".inp", "--report", base + ".json", "--quiet"],
                       capture_output=True, text=True, timeout=900)
    secs = time.perf_counter() - t0
    if r.returncode != 0:
        return ["medmesh exited %d: %s" % (r.returncode, r.stderr.strip())], {}, secs
    import meshio
    counts = []
    for ext in ("msh", "vtu", "inp"):
        m = meshio.read(base + "." + ext)
        counts.append(sum(len(b.data) for b in m.cells if b.type in FACES))
    problems, fig = check_mesh(base + ".msh")
    if len(set(counts)) != 1:
        problems.append("the .msh, .vtu and .inp have %s cells" % counts)
    untagged, total = physical_coverage(base + ".msh")
    if untagged:
        problems.append("%d of %d elements in no physical group" % (untagged, total))
    cad, _ = occ_volume_and_diagonal(path)
    fig["volume_error"] = fig["volume"] / cad - 1
    if abs(fig["volume_error"]) > 0.005:
        problems.append("volume %.6g is %.3f%% off the CAD volume %.6g" % (fig["volume"], 100 * fig["volume_error"], cad))
    return problems, fig, secs


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    medmesh, work = sys.argv[1], sys.argv[2]
    here = os.path.dirname(os.path.abspath(__file__))
    models = sys.argv[3] if len(sys.argv) > 3 else os.path.normpath(os.path.join(here, "..", "..", "..", "shared", "models"))
    os.makedirs(work, exist_ok=True)
    subprocess.run([sys.executable, "-c", MAKE_PARTS, work], check=True, stdout=subprocess.DEVNULL)
    jobs = []
    for name, thickness in GENERATED.items():
        jobs.append((name, os.path.join(work, name + ".step"), thickness / 4))
    for path in sorted(glob.glob(os.path.join(models, "*.step"))):
        _, diag = occ_volume_and_diagonal(path)
        jobs.append((os.path.splitext(os.path.basename(path))[0], path, float("%.3g" % (diag / 25))))
    failures = 0
    for name, path, size in jobs:
        problems, fig, secs = run_part(medmesh, work, path, size)
        if name in ALL_HEX and fig and fig["hex_share"] < 1 - 1e-9:
            problems.append("prismatic or plate-like part not all-hex (hex share %.4f)" % fig["hex_share"])
        if name in MOSTLY_HEX and fig and fig["hex_share"] < MOSTLY_HEX[name]:
            problems.append("thin-walled part below %.0f%% hex (hex share %.4f)" % (100 * MOSTLY_HEX[name], fig["hex_share"]))
        if fig:
            print("%-28s size %-7.3g cells %-7d hex %5.1f%%  volume %+.3f%%  min hex SJ %s  %.1f s%s" % (
                name, size, fig["cells"], 100 * fig["hex_share"], 100 * fig["volume_error"],
                "%.3f" % fig["min_hex_sj"] if fig["min_hex_sj"] is not None else "-", secs,
                "" if not problems else "  FAILED: " + "; ".join(problems)), flush=True)
        else:
            print("%-28s FAILED: %s" % (name, "; ".join(problems)), flush=True)
        failures += bool(problems)
    print("mesh parts: %d of %d failed" % (failures, len(jobs)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
