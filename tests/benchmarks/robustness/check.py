#!/usr/bin/python3
"""Independent mesh checks with meshio + numpy (no medmesh code).

Element volume: every element is split into tets from its cell centroid and the
centroids of its quadrilateral faces (exact for trilinear hexes, prisms and
pyramids with bilinear faces), using each format's node-ordering convention:
  - tetra, hexahedron, pyramid: Gmsh = VTK = Abaqus ordering;
  - wedge: Gmsh/Abaqus put the base (0,1,2) counter-clockwise seen from the
    top (3,4,5); VTK puts it clockwise (normal pointing away from the top).
"""
import sys

import meshio
import numpy as np

HEX = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
TET = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]
PYR = [(0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)]
WEDGE_GMSH = [(0, 2, 1), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)]
WEDGE_VTK = [(0, 1, 2), (3, 5, 4), (0, 3, 4, 1), (1, 4, 5, 2), (2, 5, 3, 0)]


def faces_for(ctype, fmt):
    if ctype == "tetra":
        return TET
    if ctype == "hexahedron":
        return HEX
    if ctype == "pyramid":
        return PYR
    if ctype == "wedge":
        return WEDGE_VTK if fmt == "vtu" else WEDGE_GMSH
    return None


def tetvol(a, b, c, d):
    return np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0


def element_volumes(points, conn, faces):
    """Signed volumes (n,) and the smallest sub-tet volume per element (n,)."""
    P = points[conn]  # (n, k, 3)
    c = P.mean(axis=1)
    total = np.zeros(len(conn))
    minsub = np.full(len(conn), np.inf)
    for f in faces:
        F = P[:, list(f)]
        if len(f) == 3:
            tris = [(F[:, 0], F[:, 1], F[:, 2])]
        else:
            fc = F.mean(axis=1)
            tris = [(fc, F[:, i], F[:, (i + 1) % len(f)]) for i in range(len(f))]
        for a, b, d in tris:
            v = tetvol(a, d, b, c)
            total += v
            minsub = np.minimum(minsub, v)
    return total, minsub


def check_file(path, fmt):
    res = {"file": path}
    try:
        m = meshio.read(path)
    except Exception as e:  # noqa
        res["load_error"] = f"{type(e).__name__}: {e}"[:300]
        return res
    pts = np.asarray(m.points, dtype=float)
    if pts.shape[1] == 2:
        pts = np.hstack([pts, np.zeros((len(pts), 1))])
    res["nodes"] = int(len(pts))
    counts, vols, other = {}, {}, {}
    volume = 0.0
    nonpos = 0
    neg_sub = 0
    minv = np.inf
    for cb in m.cells:
        faces = faces_for(cb.type, fmt)
        n = len(cb.data)
        if faces is None:
            other[cb.type] = other.get(cb.type, 0) + n
            continue
        v, ms = element_volumes(pts, np.asarray(cb.data), faces)
        counts[cb.type] = counts.get(cb.type, 0) + n
        vols[cb.type] = vols.get(cb.type, 0.0) + float(v.sum())
        volume += float(v.sum())
        nonpos += int((v <= 0).sum())
        neg_sub += int((ms <= 0).sum())
        if n:
            minv = min(minv, float(v.min()))
    res.update({"cells": counts, "volumes_by_type": vols, "other_cells": other,
                "volume": volume, "non_positive": nonpos, "nonpositive_subtets": neg_sub,
                "min_element_volume": (minv if np.isfinite(minv) else None)})
    return res


if __name__ == "__main__":
    for p in sys.argv[1:]:
        fmt = p.rsplit(".", 1)[-1]
        print(check_file(p, fmt))
