"""Quality metrics of a planar quad (or quad-dominant) surface mesh read from a Gmsh .msh file.

Used by quad_vs_gmsh.py for both Gmsh's meshes and medmesh's, so that the two are measured by the
same code, independent of either mesher. Only the 2D cells are read (meshio cell types "quad" and
"triangle"; points, lines and higher-order cells are ignored, so are nodes not used by a 2D cell).

Measures (see `measure`):

* quads, triangles: numbers of 2D cells of each kind.
* scaled Jacobian of a quad: the minimum over its 4 corners of the cross product of the two edge
  vectors leaving the corner (to the next and to the previous node) divided by the product of their
  lengths, i.e. the sine of the corner angle, signed. 1 for a rectangle, below 1 for any other
  shape, <= 0 for a quad that is degenerate, non-convex at a corner of 180 degrees or more, inverted
  or self-intersecting (a "bow-tie" has corners of both signs). A corner with a zero-length edge
  counts 0.
* orientation: the mesh is projected onto its own plane (the z = 0 plane if all z are 0, otherwise
  the least-squares plane of its nodes) and the sign of that plane's normal is chosen ONCE PER MESH
  so that the total signed area of its 2D cells is positive. A mesher that orders every element
  clockwise is therefore not penalised, but a single element ordered against the rest of its mesh
  (an inverted element) gets a negative scaled Jacobian.
* min / mean SJ: minimum and mean over the quads of their scaled Jacobian.
* irregular interior vertices: a vertex is on the boundary if it is an end of an edge used by one
  2D cell only; every other vertex of a 2D cell is interior, and is irregular if its valence (the
  number of 2D cells around it: quads, plus triangles if the mesh has any) is not 4.
* area: total unsigned area of the 2D cells (a sanity check against the face's area);
  boundary_length: total length of the boundary edges (a sanity check against the face's perimeter:
  a mesh that is not conforming inside the face has extra boundary edges).
* corner_bound: an upper bound of the min SJ that ANY quad mesh with the same boundary vertices
  can reach: at a boundary vertex where the mesh's boundary turns through an interior angle a
  (the sum of the cells' angles there), k quads share a, so one of them has an angle <= a / k and
  min SJ <= max over k of sin(a / k); the bound is the minimum of that over the boundary vertices
  (1 for straight, smooth and right-angled boundaries; sin(15 deg) at a 15-degree corner).
* cells_without_group: 2D cells in no physical group (the .msh files are promised to have them).
* coincident nodes (same position up to 1e-9 of the mesh's diagonal) are merged before the
  topology is looked at, and their number is reported as merged_nodes, so that duplicated nodes
  along a seam do not pass for boundary vertices.
"""

import math

import numpy as np


def plane_coordinates(points):
    """2D coordinates of 3D points lying (nearly) in one plane: x, y if all z are 0, else the
    coordinates along the two main axes of the least-squares plane through them."""
    points = np.asarray(points, dtype=float)
    if points.shape[1] == 2:
        return points.copy()
    if points.shape[0] == 0 or np.all(points[:, 2] == 0):
        return points[:, :2].copy()
    centre = points.mean(axis=0)
    _, _, axes = np.linalg.svd(points - centre, full_matrices=False)
    u, v = axes[0], axes[1]
    return np.column_stack(((points - centre) @ u, (points - centre) @ v))


def polygon_signed_areas(xy, cells):
    """Signed (shoelace) areas of polygons given as rows of node indices."""
    if len(cells) == 0:
        return np.zeros(0)
    p = xy[cells]                      # (n, k, 2)
    q = np.roll(p, -1, axis=1)
    return 0.5 * np.sum(p[:, :, 0] * q[:, :, 1] - q[:, :, 0] * p[:, :, 1], axis=1)


def quad_scaled_jacobians(xy, quads):
    """Per quad, the minimum over its corners of sin(corner angle), signed by the node order
    (positive for a counter-clockwise convex quad)."""
    if len(quads) == 0:
        return np.zeros(0)
    p = xy[quads]                      # (n, 4, 2)
    to_next = np.roll(p, -1, axis=1) - p
    to_prev = np.roll(p, 1, axis=1) - p
    cross = to_next[:, :, 0] * to_prev[:, :, 1] - to_next[:, :, 1] * to_prev[:, :, 0]
    lengths = np.linalg.norm(to_next, axis=2) * np.linalg.norm(to_prev, axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        sj = np.where(lengths > 0, cross / np.where(lengths > 0, lengths, 1.0), 0.0)
    return np.clip(sj, -1.0, 1.0).min(axis=1)


def cells_of(mesh):
    """(quads, triangles) of a meshio mesh as int arrays of node indices (linear cells only)."""
    quads, tris = [], []
    for block in mesh.cells:
        if block.type == "quad":
            quads.append(np.asarray(block.data, dtype=np.int64))
        elif block.type == "triangle":
            tris.append(np.asarray(block.data, dtype=np.int64))
    quads = np.concatenate(quads) if quads else np.zeros((0, 4), dtype=np.int64)
    tris = np.concatenate(tris) if tris else np.zeros((0, 3), dtype=np.int64)
    return quads, tris


def merge_coincident(xy, used, relative_tolerance=1e-9):
    """Map of node index -> representative index, merging used nodes at the same position (up to
    relative_tolerance times the diagonal of their bounding box); and the number merged away."""
    index = np.arange(len(xy))
    if len(used) < 2:
        return index, 0
    p = xy[used]
    diagonal = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0))) or 1.0
    keys = np.round((p - p.min(axis=0)) / (relative_tolerance * diagonal)).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    index[used] = used[first[inverse.ravel()]]
    return index, int(len(used) - len(first))


def boundary_edges(cells_lists):
    """Edges (a, b) with a < b used by exactly one cell."""
    uses = {}
    for cells in cells_lists:
        for cell in cells:
            cell = [int(v) for v in cell]
            for i, a in enumerate(cell):
                b = cell[(i + 1) % len(cell)]
                if a != b:
                    key = (a, b) if a < b else (b, a)
                    uses[key] = uses.get(key, 0) + 1
    return [e for e, k in uses.items() if k == 1]


def irregular_interior_vertices(cells_lists):
    """Number of interior vertices whose valence (number of incident cells) is not 4, and the
    valence histogram of the interior vertices. `cells_lists`: lists of node-index rows."""
    edge_uses = {}
    valence = {}
    for cells in cells_lists:
        for cell in cells:
            cell = [int(v) for v in cell]
            for v in set(cell):
                valence[v] = valence.get(v, 0) + 1
            for i, a in enumerate(cell):
                b = cell[(i + 1) % len(cell)]
                if a == b:
                    continue
                key = (a, b) if a < b else (b, a)
                edge_uses[key] = edge_uses.get(key, 0) + 1
    boundary = set()
    for (a, b), uses in edge_uses.items():
        if uses == 1:
            boundary.add(a)
            boundary.add(b)
    histogram = {}
    irregular = 0
    for v, k in valence.items():
        if v in boundary:
            continue
        histogram[k] = histogram.get(k, 0) + 1
        if k != 4:
            irregular += 1
    return irregular, dict(sorted(histogram.items()))


def corner_bound(xy, cells_lists, boundary_vertices):
    """min over boundary vertices of max_k sin(a / k), a = the interior angle there (see above)."""
    angle = {}
    for cells in cells_lists:
        for cell in cells:
            n = len(cell)
            for i in range(n):
                v, a, b = int(cell[i]), int(cell[(i + 1) % n]), int(cell[i - 1])
                if v not in boundary_vertices or a == v or b == v:
                    continue
                e1, e2 = xy[a] - xy[v], xy[b] - xy[v]
                angle[v] = angle.get(v, 0.0) + math.atan2(abs(e1[0] * e2[1] - e1[1] * e2[0]), e1 @ e2)
    bound = 1.0
    for a in angle.values():
        best = max(math.sin(min(a / k, math.pi / 2)) for k in range(1, 2 + int(a / (math.pi / 2))))
        bound = min(bound, best)
    return bound


def measure_arrays(points, quads, tris=None):
    """Metrics of a mesh given as node coordinates (n x 2 or n x 3) and cell index arrays."""
    quads = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    tris = np.zeros((0, 3), dtype=np.int64) if tris is None else np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    points = np.asarray(points, dtype=float)
    used = np.unique(np.concatenate([quads.ravel(), tris.ravel()]))
    xy = np.zeros((len(points), 2))
    if len(used):
        xy[used] = plane_coordinates(points[used])
    areas = np.concatenate([polygon_signed_areas(xy, quads), polygon_signed_areas(xy, tris)])
    flipped = bool(areas.sum() < 0)
    if flipped:                        # one orientation for the whole mesh: the plane's other side
        xy[:, 1] = -xy[:, 1]
    sj = quad_scaled_jacobians(xy, quads)
    representative, merged = merge_coincident(xy, used)
    quads, tris = representative[quads], representative[tris]
    irregular, histogram = irregular_interior_vertices([quads, tris])
    edges = np.array(boundary_edges([quads, tris]), dtype=np.int64).reshape(-1, 2)
    boundary_length = float(np.linalg.norm(xy[edges[:, 0]] - xy[edges[:, 1]], axis=1).sum())
    bound = corner_bound(xy, [quads, tris], set(edges.ravel().tolist()))
    return {
        "quads": int(len(quads)),
        "triangles": int(len(tris)),
        "min_sj": float(sj.min()) if len(sj) else math.nan,
        "mean_sj": float(sj.mean()) if len(sj) else math.nan,
        "inverted": int(np.sum(sj <= 0)),
        "irregular": int(irregular),
        "interior_valences": histogram,
        "area": float(np.abs(areas).sum()),
        "boundary_length": boundary_length,
        "corner_bound": bound,
        "merged_nodes": merged,
        "flipped": flipped,
    }


def measure(msh_path):
    """Metrics (a dict, see the module docstring) of the 2D cells of a .msh file."""
    import contextlib
    import io

    import meshio  # imported here so that the array functions work without meshio

    # meshio prints (sometimes empty) warnings on stdout and stderr
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        mesh = meshio.read(msh_path)
    quads, tris = cells_of(mesh)
    result = measure_arrays(mesh.points, quads, tris)
    physical = mesh.cell_data.get("gmsh:physical")
    result["cells_without_group"] = sum(
        int(len(block.data)) if physical is None or physical[k] is None else int((np.asarray(physical[k]) <= 0).sum())
        for k, block in enumerate(mesh.cells) if block.type in ("quad", "triangle"))
    return result
