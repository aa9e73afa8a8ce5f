"""Checks of quad_metrics.py (the metric code of quad_vs_gmsh.py) on hand-made meshes whose
quads, scaled Jacobians and irregular vertices are known, written to Gmsh MSH 4.1 files with meshio
and read back the way the benchmark reads them.

Run with Debian's interpreter (it has meshio and numpy):  /usr/bin/python3 tests/benchmarks/test_quad_metrics.py
Plain asserts; exit code 0 when every check passes, 1 otherwise.
"""

import math
import os
import sys
import tempfile
import traceback

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import quad_metrics  # noqa: E402


def grid(nx, ny, dx=1.0, dy=1.0):
    """Structured nx x ny quad grid, counter-clockwise quads, nodes row by row."""
    pts = np.array([[i * dx, j * dy, 0.0] for j in range(ny + 1) for i in range(nx + 1)])
    node = lambda i, j: j * (nx + 1) + i  # noqa: E731
    quads = np.array([[node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)]
                      for j in range(ny) for i in range(nx)])
    return pts, quads


def write_and_measure(tmp, name, points, quads=None, tris=None):
    import meshio

    cells = []
    if quads is not None and len(quads):
        cells.append(("quad", np.asarray(quads)))
    if tris is not None and len(tris):
        cells.append(("triangle", np.asarray(tris)))
    points = np.asarray(points, dtype=float)
    mesh = meshio.Mesh(points, cells,
                       point_data={"gmsh:dim_tags": np.tile([2, 1], (len(points), 1))},
                       cell_data={"gmsh:physical": [np.ones(len(c[1]), dtype=int) for c in cells],
                                  "gmsh:geometrical": [np.full(len(c[1]), k + 1) for k, c in enumerate(cells)]})
    path = os.path.join(tmp, name + ".msh")
    meshio.write(path, mesh, file_format="gmsh", binary=False)
    with open(path) as f:
        head = f.read(200)
    assert "$MeshFormat\n4.1" in head, f"{path} is not MSH 4.1: {head[:40]!r}"
    return quad_metrics.measure(path)


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol


def check_structured_grid(tmp):
    pts, quads = grid(6, 4)
    m = write_and_measure(tmp, "grid", pts, quads)
    assert m["quads"] == 24 and m["triangles"] == 0, m
    assert m["irregular"] == 0, m
    assert m["interior_valences"] == {4: 5 * 3}, m
    assert close(m["min_sj"], 1) and close(m["mean_sj"], 1), m
    assert close(m["area"], 24) and close(m["boundary_length"], 20) and close(m["corner_bound"], 1), m
    assert not m["flipped"] and m["merged_nodes"] == 0 and m["cells_without_group"] == 0, m


def check_cells_without_physical_group(tmp):
    import contextlib
    import io

    import meshio

    pts, quads = grid(2, 1)
    path = os.path.join(tmp, "no_group.msh")
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        meshio.write(path, meshio.Mesh(pts, [("quad", quads)]), file_format="gmsh22", binary=False)
    m = quad_metrics.measure(path)
    assert m["quads"] == 2 and m["cells_without_group"] == 2 and close(m["min_sj"], 1), m


def check_duplicated_seam_nodes(tmp):
    # The 6 x 4 grid as two 3 x 4 blocks whose shared column of nodes is duplicated: the duplicates
    # are merged, so the seam is interior (no extra boundary, no vertex passing for boundary).
    pts, quads = grid(6, 4)
    n = len(pts)
    seam = [j * 7 + 3 for j in range(5)]
    extra = pts[seam]
    copy_of = {v: n + k for k, v in enumerate(seam)}
    right = np.array([[copy_of.get(int(v), int(v)) if (k % 6) >= 3 else int(v) for v in q]
                      for k, q in enumerate(quads)])
    m = write_and_measure(tmp, "seam", np.vstack([pts, extra]), right)
    assert m["merged_nodes"] == 5 and m["irregular"] == 0 and m["interior_valences"] == {4: 15}, m
    assert close(m["boundary_length"], 20), m


def check_clockwise_mesh_is_not_penalised(tmp):
    pts, quads = grid(5, 3, 0.5, 2.0)   # rectangles, not squares: SJ is still 1
    m = write_and_measure(tmp, "grid_cw", pts, quads[:, ::-1])
    assert m["flipped"], m
    assert close(m["min_sj"], 1) and close(m["mean_sj"], 1) and m["irregular"] == 0, m


def check_skewed_quads(tmp):
    # One rhombus of 60 degrees: SJ = sin(60) exactly.
    h = math.sqrt(3) / 2
    m = write_and_measure(tmp, "rhombus", [[0, 0, 0], [1, 0, 0], [1.5, h, 0], [0.5, h, 0]], [[0, 1, 2, 3]])
    assert m["quads"] == 1 and close(m["min_sj"], h) and close(m["mean_sj"], h), m
    assert m["irregular"] == 0 and m["interior_valences"] == {}, m
    assert close(m["corner_bound"], h), m    # 60 and 120 degree corners: max(sin 60, sin 120 / ...)

    # 2 x 2 grid whose centre node moves from (1, 1) to (1.5, 1): the two quads left of it get
    # min SJ 2/sqrt(5) (corner sines 1, 2/sqrt5, 2/sqrt5, 1), the two right of it sin of the corner
    # at the moved node between (0.5, -1) and (0.5, 1) ... computed below from the geometry.
    pts, quads = grid(2, 2)
    pts[4] = [1.5, 1.0, 0.0]
    m = write_and_measure(tmp, "moved_centre", pts, quads)
    left = 2 / math.sqrt(5)
    # right quads, e.g. (1,0) (2,0) (2,1) (1.5,1): corner at (1.5,1) between (-0.5,-1) and (0.5,0):
    # cross((-0.5,-1) -> next is (1,0)-(1.5,1) = (-0.5,-1), prev (2,1)-(1.5,1) = (0.5,0))
    # = (-0.5)(0) - (-1)(0.5) = 0.5, lengths sqrt(1.25) * 0.5 -> 1/sqrt(1.25) = 2/sqrt5 as well;
    # corner at (1,0) between (1,0) and (0.5,1): 1 / sqrt(1.25) = 2/sqrt5; the others are 1.
    assert m["quads"] == 4 and close(m["min_sj"], left) and close(m["mean_sj"], left), m
    assert m["irregular"] == 0 and m["interior_valences"] == {4: 1}, m

    # Trapezoid with a 45-degree corner: min SJ = sin(45).
    m = write_and_measure(tmp, "trapezoid", [[0, 0, 0], [3, 0, 0], [2, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
    assert close(m["min_sj"], math.sqrt(0.5)), m
    assert close(m["mean_sj"], math.sqrt(0.5)), m


def check_inverted_and_bowtie(tmp):
    # 3 x 1 strip with its middle quad ordered clockwise: an inverted element, SJ -1 (and the mesh
    # as a whole is not flipped, so the other two stay at +1).
    pts, quads = grid(3, 1)
    quads = quads.copy()
    quads[1] = quads[1][::-1]
    m = write_and_measure(tmp, "inverted", pts, quads)
    assert not m["flipped"], m
    assert close(m["min_sj"], -1) and close(m["mean_sj"], 1 / 3) and m["inverted"] == 1, m

    # Bow-tie (self-intersecting) quad next to two regular squares.
    pts = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0], [-1, 0, 0], [-1, 1, 0]]
    quads = [[0, 1, 2, 3], [1, 4, 5, 2], [6, 0, 3, 7]]
    m_ok = write_and_measure(tmp, "three_squares", pts, quads)
    assert close(m_ok["min_sj"], 1), m_ok
    bowtie = [[0, 2, 1, 3], [1, 4, 5, 2], [6, 0, 3, 7]]
    m = write_and_measure(tmp, "bowtie", pts, bowtie)
    assert m["min_sj"] < 0 and m["inverted"] == 1, m
    # corners: (0,0) between (1,1) and (0,1): +sin 45; (1,1) between (0,-1) and (-1,-1): -sin 45
    assert close(m["min_sj"], -math.sqrt(0.5)), m

    # A non-convex (dart) quad: the reflex corner has a negative sine.
    m = write_and_measure(tmp, "dart", [[0, 0, 0], [2, 1, 0], [0, 2, 0], [0.5, 1, 0]], [[0, 1, 2, 3]])
    assert m["min_sj"] < 0, m


def check_irregular_vertices(tmp):
    # Triangle split into 3 quads around its centroid: one interior vertex of valence 3.
    a, b, c = np.array([0.0, 0]), np.array([4.0, 0]), np.array([1.0, 3])
    g = (a + b + c) / 3
    pts = [a, b, c, (a + b) / 2, (b + c) / 2, (c + a) / 2, g]
    pts = [[p[0], p[1], 0.0] for p in pts]
    quads = [[0, 3, 6, 5], [3, 1, 4, 6], [6, 4, 2, 5]]
    m = write_and_measure(tmp, "tri_split", pts, quads)
    assert m["quads"] == 3 and m["irregular"] == 1 and m["interior_valences"] == {3: 1}, m
    assert m["min_sj"] > 0, m
    # corner angles 71.6, 45 and 63.4 degrees: no quad mesh of it does better than sin(45)
    assert close(m["corner_bound"], math.sqrt(0.5)) and m["min_sj"] <= m["corner_bound"] + 1e-12, m

    # Pentagon split into 5 quads around its centre: one interior vertex of valence 5.
    corners = [[math.cos(2 * math.pi * k / 5), math.sin(2 * math.pi * k / 5)] for k in range(5)]
    mids = [[(corners[k][0] + corners[(k + 1) % 5][0]) / 2, (corners[k][1] + corners[(k + 1) % 5][1]) / 2]
            for k in range(5)]
    pts = [[p[0], p[1], 0.0] for p in corners + mids] + [[0.0, 0.0, 0.0]]
    centre = 10
    quads = [[centre, 5 + (k - 1) % 5, k, 5 + k] for k in range(5)]
    m = write_and_measure(tmp, "pentagon", pts, quads)
    assert m["quads"] == 5 and m["irregular"] == 1 and m["interior_valences"] == {5: 1}, m
    assert m["min_sj"] > 0 and not m["flipped"], m

    # A grid with a square hole: vertices around the hole are boundary, not irregular.
    pts, quads = grid(3, 3)
    holed = np.array([q for k, q in enumerate(quads) if k != 4])
    m = write_and_measure(tmp, "grid_hole", pts, holed)
    assert m["quads"] == 8 and m["irregular"] == 0 and m["interior_valences"] == {}, m

    # Mixed mesh, as Gmsh writes it (one surface entity with a triangle block and a quad block;
    # meshio's writer cannot produce this, so the MSH 4.1 text is written here): one square cut
    # into two triangles next to a quad. The valence counts triangles; no vertex is interior.
    path = os.path.join(tmp, "mixed.msh")
    with open(path, "w") as f:
        f.write(MIXED_MSH)
    m = quad_metrics.measure(path)
    assert m["quads"] == 1 and m["triangles"] == 2 and m["irregular"] == 0, m
    assert close(m["area"], 2) and close(m["min_sj"], 1), m


MIXED_MSH = """$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
2 7 "face"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 2 1 0 1 7 0
$EndEntities
$Nodes
1 6 1 6
2 1 0 6
1
2
3
4
5
6
0 0 0
1 0 0
1 1 0
0 1 0
2 0 0
2 1 0
$EndNodes
$Elements
2 3 1 3
2 1 2 2
1 1 2 3
2 1 3 4
2 1 3 1
3 2 5 6 3
$EndElements
"""


def check_tilted_plane(tmp):
    # The structured grid and the rhombus rotated into a tilted plane of 3D space (as a planar face
    # of a CAD part is meshed): same figures.
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14)
    ang = 0.7
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + math.sin(ang) * k + (1 - math.cos(ang)) * (k @ k)
    pts, quads = grid(4, 3, 1.0, 0.5)
    moved = pts @ rot.T + np.array([10.0, -5.0, 2.0])
    m = write_and_measure(tmp, "tilted_grid", moved, quads)
    assert m["irregular"] == 0 and close(m["min_sj"], 1, 1e-9) and close(m["area"], 6, 1e-9), m
    h = math.sqrt(3) / 2
    rh = np.array([[0, 0, 0], [1, 0, 0], [1.5, h, 0], [0.5, h, 0]]) @ rot.T
    m = write_and_measure(tmp, "tilted_rhombus_cw", rh, [[3, 2, 1, 0]])
    assert close(m["min_sj"], h, 1e-9), m


def check_gmsh_mesh(tmp):
    # A mesh written by Gmsh itself (recombined, blossom full-quad): read back with every quad,
    # none inverted, the face's area, and Gmsh's own element quality "minSJ" per quad if the
    # module has getElementQualities (Gmsh >= 4.9; Debian's 4.8 has not).
    try:
        import gmsh
    except ImportError:
        print("  (gmsh module not available: skipped)")
        return
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        outer = occ.addRectangle(0, 0, 0, 4, 3)
        hole = occ.addDisk(1.5, 1.5, 0, 0.6, 0.6)
        occ.cut([(2, outer)], [(2, hole)])
        occ.synchronize()
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 3)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.25)
        gmsh.model.mesh.generate(2)
        types, tags, _ = gmsh.model.mesh.getElements(2)
        quad_tags = [t for ty, tt in zip(types, tags) if ty == 3 for t in tt]
        theirs = None
        if hasattr(gmsh.model.mesh, "getElementQualities"):
            theirs = np.array(gmsh.model.mesh.getElementQualities(quad_tags, "minSJ"))
        path = os.path.join(tmp, "gmsh_quads.msh")
        gmsh.write(path)
    finally:
        gmsh.finalize()
    m = quad_metrics.measure(path)
    assert m["quads"] == len(quad_tags) > 100 and m["triangles"] == 0, m
    assert 0.2 < m["min_sj"] <= m["mean_sj"] < 1 and m["inverted"] == 0, m
    # the polygonal hole of edge ~0.25 on a radius of 0.6 is a little smaller than the circle
    assert abs(m["area"] - (12 - math.pi * 0.36)) < 0.05, m
    if theirs is not None:
        assert close(m["min_sj"], float(theirs.min()), 1e-6), (m["min_sj"], theirs.min())


CHECKS = [check_structured_grid, check_cells_without_physical_group, check_duplicated_seam_nodes, check_clockwise_mesh_is_not_penalised, check_skewed_quads,
          check_inverted_and_bowtie, check_irregular_vertices, check_tilted_plane,
          check_gmsh_mesh]


def main():
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for check in CHECKS:
            try:
                check(tmp)
                print(f"ok   {check.__name__}")
            except Exception:  # noqa: BLE001 - report every failing check, then fail
                failures += 1
                print(f"FAIL {check.__name__}")
                traceback.print_exc()
    print(f"{len(CHECKS) - failures}/{len(CHECKS)} checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
