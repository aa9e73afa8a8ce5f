"""Deterministic set of planar test faces for the quad-meshing benchmark (quad_vs_gmsh.py).

Writes one medmesh JSON face file per face into a directory:

    /usr/bin/python3 tests/benchmarks/bench_faces.py DIR

Format: {"loops": [{"points": [[x, y], ...], "bulges": [b0, ...]}, ...]}, first loop the outer
boundary (counter-clockwise here), the others holes; bulge b_i = tan(theta / 4) of the arc from point
i to point i + 1, positive counter-clockwise, 0 for a straight piece. The faces are rectangles, L, T,
U and plus shapes, plates with round and polygonal holes, a slotted plate, rounded rectangles, a disc,
an annulus, a quarter ring, a flange, triangles, a trapezoid, a hexagon with a hole, a thin strip and
seeded random star polygons with holes. Every face is checked with shapely (arcs flattened) to be a
valid polygon before it is written.
"""

import json
import math
import os
import random
import sys

FILLET = math.tan(math.pi / 8)   # bulge of a 90-degree arc


def loop(points, bulges=None):
    out = {"points": [[round(float(x), 12), round(float(y), 12)] for x, y in points]}
    if bulges is not None and any(b != 0 for b in bulges):
        out["bulges"] = [float(b) for b in bulges]
    return out


def circle(cx, cy, r):
    """A circle as two semicircular arcs (counter-clockwise)."""
    return loop([(cx - r, cy), (cx + r, cy)], [1.0, 1.0])


def rect(x0, y0, x1, y1):
    return loop([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


def rounded_rect(x0, y0, x1, y1, r):
    pts = [(x0 + r, y0), (x1 - r, y0), (x1, y0 + r), (x1, y1 - r), (x1 - r, y1), (x0 + r, y1),
           (x0, y1 - r), (x0, y0 + r)]
    return loop(pts, [0, FILLET, 0, FILLET, 0, FILLET, 0, FILLET])


def regular_polygon(cx, cy, r, n, phase=0.0, clockwise=False):
    pts = [(cx + r * math.cos(phase + 2 * math.pi * k / n), cy + r * math.sin(phase + 2 * math.pi * k / n))
           for k in range(n)]
    return loop(pts[::-1] if clockwise else pts)


def slot(cx, cy, length, r):
    """Stadium of straight length `length` and end radius r, centred at (cx, cy), horizontal."""
    h = length / 2
    return loop([(cx - h, cy - r), (cx + h, cy - r), (cx + h, cy + r), (cx - h, cy + r)], [0, 1, 0, 1])


def random_star_with_holes(seed, n, radius):
    """Star-shaped polygon of n vertices at radii in [0.6, 1] * radius (angles jittered), with two
    holes inside its kernel: a circle and a square, or two circles (seeded, deterministic)."""
    g = random.Random(seed)
    pts = []
    for k in range(n):
        a = 2 * math.pi * (k + g.uniform(-0.3, 0.3)) / n
        r = radius * g.uniform(0.6, 1.0)
        pts.append((r * math.cos(a), r * math.sin(a)))
    a = g.uniform(0, math.pi)
    d = 0.25 * radius
    c1 = (d * math.cos(a), d * math.sin(a))
    c2 = (-d * math.cos(a), -d * math.sin(a))
    holes = [circle(c1[0], c1[1], 0.1 * radius)]
    if seed % 2:
        s = 0.08 * radius
        holes.append(regular_polygon(c2[0], c2[1], s * math.sqrt(2), 4, math.pi / 4 + a))
    else:
        holes.append(circle(c2[0], c2[1], 0.07 * radius))
    return [loop(pts)] + holes


def faces():
    """(name, loops) of every generated face, in a fixed order."""
    f = []
    f.append(("rectangle", [rect(0, 0, 10, 4)]))
    f.append(("square", [rect(0, 0, 5, 5)]))
    f.append(("thin_strip", [rect(0, 0, 20, 1)]))
    f.append(("l_shape", [loop([(0, 0), (8, 0), (8, 2), (2, 2), (2, 6), (0, 6)])]))
    f.append(("t_shape", [loop([(0, 4), (0, 6), (9, 6), (9, 4), (5.5, 4), (5.5, 0), (3.5, 0), (3.5, 4)][::-1])]))
    f.append(("u_shape", [loop([(0, 0), (7, 0), (7, 6), (5, 6), (5, 2), (2, 2), (2, 6), (0, 6)])]))
    f.append(("plus_shape", [loop([(2, 0), (4, 0), (4, 2), (6, 2), (6, 4), (4, 4), (4, 6), (2, 6), (2, 4),
                                   (0, 4), (0, 2), (2, 2)])]))
    f.append(("plate_one_hole", [rect(0, 0, 8, 5), circle(3, 2.5, 1.2)]))
    f.append(("plate_four_holes", [rect(0, 0, 10, 6)] + [circle(x, y, 0.6) for x in (2, 8) for y in (1.5, 4.5)]))
    f.append(("plate_slot_hole", [rect(0, 0, 10, 4), slot(5, 2, 4, 0.7)]))
    f.append(("rounded_rectangle", [rounded_rect(0, 0, 9, 5, 1.5)]))
    f.append(("rounded_plate_holes", [rounded_rect(0, 0, 12, 6, 1), circle(3, 3, 1), circle(9, 3, 1),
                                      rect(5.5, 2, 6.5, 4)]))
    f.append(("disc", [circle(0, 0, 3)]))
    f.append(("annulus", [circle(0, 0, 3), circle(0, 0, 1.5)]))
    # quarter ring: inner radius 2, outer 5, from 0 to 90 degrees (arcs of +90 and -90 degrees)
    f.append(("quarter_ring", [loop([(2, 0), (5, 0), (0, 5), (0, 2)], [0, FILLET, 0, -FILLET])]))
    f.append(("flange", [circle(0, 0, 5), circle(0, 0, 2)] +
              [circle(3.5 * math.cos(2 * math.pi * k / 6), 3.5 * math.sin(2 * math.pi * k / 6), 0.45)
               for k in range(6)]))
    f.append(("triangle", [loop([(0, 0), (6, 0), (2, 5)])]))
    f.append(("sharp_triangle", [loop([(0, 0), (10, 0), (10, 2.7)])]))   # a 15-degree corner
    f.append(("trapezoid", [loop([(0, 0), (10, 0), (7, 4), (2, 4)])]))
    f.append(("hexagon_hole", [regular_polygon(0, 0, 4, 6), regular_polygon(0, 0, 1.5, 6, math.pi / 6, True)]))
    for seed, n in ((1, 12), (2, 16), (3, 20)):
        f.append((f"random_{seed}", random_star_with_holes(seed, n, 5.0)))
    return f


def flatten(lp, step_angle=math.pi / 36):
    """Polyline of a loop with its arcs sampled (for validation)."""
    pts, bul = lp["points"], lp.get("bulges", [0] * len(lp["points"]))
    out = []
    for i, p in enumerate(pts):
        q = pts[(i + 1) % len(pts)]
        out.append(tuple(p))
        b = bul[i]
        if b == 0:
            continue
        theta = 4 * math.atan(b)
        mx, my = (p[0] + q[0]) / 2, (p[1] + q[1]) / 2
        dx, dy = q[0] - p[0], q[1] - p[1]
        c = math.hypot(dx, dy)
        nx, ny = -dy / c, dx / c
        off = (c / 2) / math.tan(theta / 2)
        cx, cy = mx + nx * off, my + ny * off
        r = math.hypot(p[0] - cx, p[1] - cy)
        a0 = math.atan2(p[1] - cy, p[0] - cx)
        k = max(2, int(abs(theta) / step_angle))
        for j in range(1, k):
            a = a0 + theta * j / k
            out.append((cx + r * math.cos(a), cy + r * math.sin(a)))
    return out


def check(name, loops):
    from shapely.geometry import Polygon

    outer = Polygon(flatten(loops[0]))
    assert outer.is_valid, f"{name}: outer loop is not a simple polygon"
    holes = [Polygon(flatten(lp)) for lp in loops[1:]]
    for k, h in enumerate(holes):
        assert h.is_valid and outer.buffer(-1e-9).contains(h), f"{name}: hole {k + 1} is not inside the outer loop"
        for h2 in holes[k + 1:]:
            assert not h.intersects(h2), f"{name}: holes intersect"
    face = Polygon(outer.exterior.coords, [h.exterior.coords for h in holes])
    assert face.is_valid and face.area > 0, name
    return face.area


def write_faces(directory):
    """Writes every face into `directory` as NAME.json; returns the paths in order."""
    os.makedirs(directory, exist_ok=True)
    paths = []
    for name, loops in faces():
        check(name, loops)
        path = os.path.join(directory, name + ".json")
        with open(path, "w") as f:
            f.write('{"loops": [\n  ' + ",\n  ".join(json.dumps(lp) for lp in loops) + "\n]}\n")
        paths.append(path)
    return paths


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} DIR")
    for p in write_faces(sys.argv[1]):
        print(p)
