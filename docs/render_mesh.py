"""Renders the outside of a 3D mesh to a PNG (the README's pictures of `medmesh mesh` results).

A small z-buffer rasteriser in numpy, so that making the pictures needs nothing beyond Debian's
python3-meshio and python3-numpy: the faces of the cells used by one cell only (the boundary) are
projected orthographically along a view direction, filled with flat (Lambert) shading in a colour per
meshing scheme (the .vtu cell data `scheme`: sweep blue, mapped green, tet orange) or per kernel, and
their edges drawn dark. The PNG is written with zlib.

Usage: /usr/bin/python3 docs/render_mesh.py MESH.vtu OUT.png [--view AZIMUTH ELEVATION] [--width W]
       [--height H] [--color scheme|kernel]
"""
import argparse
import struct
import sys
import zlib

import numpy as np

FACES = {  # local faces of each cell type, outward for positively oriented cells (meshio/VTK order)
    "tetra": [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)],
    "hexahedron": [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)],
    "wedge": [(0, 2, 1), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)],
    "pyramid": [(0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
}
SCHEME_COLOURS = {1: (0.35, 0.55, 0.85), 2: (0.40, 0.72, 0.45), 3: (0.93, 0.62, 0.30), 0: (0.7, 0.7, 0.7)}
PALETTE = [(0.35, 0.55, 0.85), (0.93, 0.62, 0.30), (0.40, 0.72, 0.45), (0.80, 0.40, 0.45),
           (0.60, 0.50, 0.80), (0.55, 0.75, 0.80), (0.85, 0.75, 0.35), (0.60, 0.60, 0.60)]


def boundary_faces(mesh, colour_by):
    """(faces as node-id tuples, colour value per face) for faces used by exactly one cell."""
    seen = {}
    for bi, block in enumerate(mesh.cells):
        if block.type not in FACES:
            continue
        data = mesh.cell_data.get(colour_by)
        values = np.asarray(data[bi]).ravel() if data is not None else np.zeros(len(block.data))
        for ci, cell in enumerate(np.asarray(block.data)):
            for f in FACES[block.type]:
                ids = tuple(int(cell[k]) for k in f)
                key = tuple(sorted(ids))
                if key in seen:
                    seen[key] = None
                else:
                    seen[key] = (ids, int(values[ci]))
    faces = [v for v in seen.values() if v is not None]
    return [f[0] for f in faces], [f[1] for f in faces]


def render(points, faces, values, colour_by, view, width, height):
    az, el = np.radians(view[0]), np.radians(view[1])
    d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])  # towards the viewer
    right = np.cross([0, 0, 1], d)
    right /= np.linalg.norm(right)
    up = np.cross(d, right)
    p2 = np.stack([points @ right, points @ up], axis=1)
    depth = points @ d
    lo, hi = p2.min(axis=0), p2.max(axis=0)
    scale = 0.92 * min(width / (hi[0] - lo[0]), height / (hi[1] - lo[1]))
    centre = (lo + hi) / 2
    px = (p2 - centre) * scale * np.array([1, -1]) + np.array([width / 2, height / 2])
    image = np.ones((height, width, 3))
    zbuf = np.full((height, width), -np.inf)
    light = d + 0.6 * up + 0.3 * right
    light /= np.linalg.norm(light)
    edges = []
    for ids, value in zip(faces, values):
        pts = points[list(ids)]
        n = np.cross(pts[1] - pts[0], pts[2] - pts[0])
        if len(ids) == 4:
            n = n + np.cross(pts[2] - pts[0], pts[3] - pts[0])
        norm = np.linalg.norm(n)
        if norm == 0 or n @ d <= 0:
            continue  # back face
        n /= norm
        base = SCHEME_COLOURS.get(value, (0.7, 0.7, 0.7)) if colour_by == "scheme" else PALETTE[value % len(PALETTE)]
        shade = 0.35 + 0.65 * max(0.0, float(n @ light))
        colour = np.array(base) * shade
        for tri in ([0, 1, 2], [0, 2, 3]) if len(ids) == 4 else ([0, 1, 2],):
            fill_triangle(image, zbuf, px[[ids[t] for t in tri]], depth[[ids[t] for t in tri]], colour)
        edges.append(ids)
    eps = 1e-3 * (depth.max() - depth.min() + 1e-30)
    for ids in edges:
        for a, b in zip(ids, ids[1:] + ids[:1]):
            draw_line(image, zbuf, px[a], px[b], depth[a] + eps, depth[b] + eps)
    return image


def fill_triangle(image, zbuf, p, z, colour):
    h, w = zbuf.shape
    x0, x1 = max(int(np.floor(p[:, 0].min())), 0), min(int(np.ceil(p[:, 0].max())), w - 1)
    y0, y1 = max(int(np.floor(p[:, 1].min())), 0), min(int(np.ceil(p[:, 1].max())), h - 1)
    if x0 > x1 or y0 > y1:
        return
    xs, ys = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
    (ax, ay), (bx, by), (cx, cy) = p
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if abs(area) < 1e-12:
        return
    w0 = ((bx - xs) * (cy - ys) - (by - ys) * (cx - xs)) / area
    w1 = ((cx - xs) * (ay - ys) - (cy - ys) * (ax - xs)) / area
    w2 = 1 - w0 - w1
    inside = (w0 >= -1e-9) & (w1 >= -1e-9) & (w2 >= -1e-9)
    zz = w0 * z[0] + w1 * z[1] + w2 * z[2]
    sub = zbuf[y0:y1 + 1, x0:x1 + 1]
    mask = inside & (zz > sub)
    sub[mask] = zz[mask]
    image[y0:y1 + 1, x0:x1 + 1][mask] = colour


def draw_line(image, zbuf, a, b, za, zb):
    h, w = zbuf.shape
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) + 1
    t = np.linspace(0, 1, n + 1)
    x = (a[0] + t * (b[0] - a[0])).astype(int)
    y = (a[1] + t * (b[1] - a[1])).astype(int)
    z = za + t * (zb - za)
    ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    x, y, z = x[ok], y[ok], z[ok]
    visible = z >= zbuf[y, x]
    image[y[visible], x[visible]] *= 0.35


def write_png(path, image):
    rgb = (np.clip(image, 0, 1) * 255).astype(np.uint8)
    raw = b"".join(b"\x00" + row.tobytes() for row in rgb)
    h, w = rgb.shape[:2]

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    import meshio
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("png")
    ap.add_argument("--view", type=float, nargs=2, default=(-55.0, 30.0), metavar=("AZIMUTH", "ELEVATION"))
    ap.add_argument("--width", type=int, default=900)
    ap.add_argument("--height", type=int, default=600)
    ap.add_argument("--color", choices=("scheme", "kernel"), default="scheme")
    a = ap.parse_args()
    mesh = meshio.read(a.mesh)
    faces, values = boundary_faces(mesh, a.color)
    if not faces:
        print("render_mesh: %s has no 3D cells" % a.mesh, file=sys.stderr)
        return 3
    image = render(np.asarray(mesh.points, dtype=float), faces, values, a.color, a.view, a.width, a.height)
    write_png(a.png, image)
    return 0


if __name__ == "__main__":
    sys.exit(main())
