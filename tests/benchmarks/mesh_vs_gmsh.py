"""Side-by-side benchmark of `medmesh mesh` against Gmsh 4.8 on solids (issue 5, item 12).

For each solid model (default: every ../shared/models/*.step) and one size per model (the bounding-box
diagonal / --divisions, default 25, as scripts/bench-mesh) three meshes are made:

* Gmsh tets: Debian's Gmsh 4.8 Python module, its default 3D mesher (Delaunay), size imposed with
  Mesh.MeshSizeMin = Mesh.MeshSizeMax = size;
* Gmsh all-hex: the trivial all-hex peer, Mesh.SubdivisionAlgorithm = 2 (every tet split into 4 hexes)
  at size 2 * size (the split halves the edges back to about `size`);
* medmesh: `MEDMESH mesh MODEL --size SIZE -o OUT.msh`, timed as a subprocess (wall clock).

The time ratio is given twice: against Gmsh's seconds inside its process (import to write: no process
start, no loading of Gmsh's libraries, which medmesh's figure includes), and against the wall clock of
the whole Gmsh process (Python start, `import gmsh`, meshing, writing: the equal footing of two commands).

Each Gmsh run is its own subprocess (this script with --gmsh-run), so that a crash or a hang is recorded
as a failure, not fatal; its seconds are measured inside that process from importing the model to
writing the .msh file. The three .msh files are then measured by the same code here (meshio reader,
numpy): element counts, volume by element type (hex share of the volume), min and mean hex scaled
Jacobian with Verdict's corner definition (the same as meshing/quality.cpp, computed independently),
and inverted elements (any negative corner Jacobian).

Goals (issue 5, item 12): hex share >= 80% on thin-walled parts, min hex SJ >= 0.2, mean >= 0.6 per
model, medmesh's time at most 2x Gmsh's tet meshing time.

Run with Debian's interpreter:
    /usr/bin/python3 tests/benchmarks/mesh_vs_gmsh.py --medmesh build/medmesh --out out/bench-mesh-vs-gmsh.md
(the .md gets the full table and the README's compact one; `--table-from OUT.json` prints the compact one
again from the JSON summary.)

`--repeat N` times medmesh (and the baseline) and Gmsh's tets N times each, alternating, and keeps
the best of each. `--baseline OTHER_MEDMESH` also runs another build (e.g. main's) on each model in the same loop, right
before this one, and adds a table of both times, the speed-up and whether the two meshes have the same
element count and hex share (a faster build must not change the result).
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import time

import numpy as np

HEX_CORNERS = [(0, 1, 3, 4), (1, 2, 0, 5), (2, 3, 1, 6), (3, 0, 2, 7),
               (4, 7, 5, 0), (5, 4, 6, 1), (6, 5, 7, 2), (7, 6, 4, 3)]


def gmsh_run(model, size, mode, out):
    """In a subprocess: mesh `model` with Gmsh and write `out`; prints the seconds."""
    import gmsh
    t0 = time.perf_counter()
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.occ.importShapes(model)
    gmsh.model.occ.synchronize()
    h = size if mode == "tet" else 2 * size
    gmsh.option.setNumber("Mesh.MeshSizeMin", h)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    if mode == "hex":
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
    gmsh.model.mesh.generate(3)
    gmsh.write(out)
    gmsh.finalize()
    print("%.6f" % (time.perf_counter() - t0))


def diagonal(model):
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.occ.importShapes(model)
    gmsh.model.occ.synchronize()
    x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(-1, -1)
    gmsh.finalize()
    return ((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2) ** 0.5


def tet_volumes(p):
    return np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0])) / 6


def measure(path):
    import meshio
    m = meshio.read(path)
    pts = np.asarray(m.points, dtype=float)
    out = {"cells": {}, "volume": {}, "inverted": 0}
    hex_sj = []
    for block in m.cells:
        t, c = block.type, np.asarray(block.data)
        if t not in ("tetra", "hexahedron", "wedge", "pyramid"):
            continue
        out["cells"][t] = out["cells"].get(t, 0) + len(c)
        p = pts[c]
        if t == "tetra":
            v = tet_volumes(p)
            out["inverted"] += int(np.sum(v <= 0))
        elif t == "hexahedron":
            # 6 tets on the diagonal 0-6 (exact for planar faces, good enough for the share).
            v = sum(tet_volumes(p[:, list(k)]) for k in
                    [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)])
            sj = None
            for k in HEX_CORNERS:
                e = [p[:, k[j]] - p[:, k[0]] for j in (1, 2, 3)]
                e = [x / np.maximum(np.linalg.norm(x, axis=1), 1e-300)[:, None] for x in e]
                d = np.einsum("ij,ij->i", e[0], np.cross(e[1], e[2]))
                sj = d if sj is None else np.minimum(sj, d)
            hex_sj.append(sj)
            out["inverted"] += int(np.sum(sj <= 0))
        elif t == "wedge":
            v = sum(tet_volumes(p[:, list(k)]) for k in [(0, 1, 2, 3), (1, 2, 3, 4), (2, 3, 4, 5)])
        else:
            v = tet_volumes(p[:, [0, 1, 2, 4]]) + tet_volumes(p[:, [0, 2, 3, 4]])
        out["volume"][t] = out["volume"].get(t, 0.0) + float(np.sum(np.abs(v)))
    total = sum(out["volume"].values())
    out["hex_share"] = out["volume"].get("hexahedron", 0.0) / total if total > 0 else 0.0
    out["elements"] = sum(out["cells"].values())
    if hex_sj:
        s = np.concatenate(hex_sj)
        out["hex_sj"] = (float(s.min()), float(s.mean()))
    return out


def run_gmsh(model, size, mode, out, timeout):
    """(seconds inside the process, wall seconds of the whole process, error)."""
    t0 = time.perf_counter()
    try:
        r = subprocess.run([sys.executable, __file__, "--gmsh-run", model, str(size), mode, out],
                           capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, None, "timeout"
    wall = time.perf_counter() - t0
    if r.returncode != 0 or not os.path.exists(out):
        return None, None, "exit %d" % r.returncode
    return float(r.stdout.strip().splitlines()[-1]), wall, None


def run_medmesh(medmesh, model, size, out, report, timeout):
    t0 = time.perf_counter()
    try:
        r = subprocess.run([medmesh, "mesh", model, "--size", str(size), "-o", out, "--report", report, "--quiet"],
                           capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "timeout"
    secs = time.perf_counter() - t0
    if r.returncode != 0 or not os.path.exists(out):
        return None, "exit %d: %s" % (r.returncode, r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "")
    return secs, None


def cell(meas, secs, err):
    if err:
        return ["failed (%s)" % err] + ["-"] * 4
    sj = "%.3f / %.3f" % meas["hex_sj"] if "hex_sj" in meas else "-"
    return ["%.1f%%" % (100 * meas["hex_share"]), sj, "%d" % meas["elements"],
            "%d" % meas["inverted"], "%.2f" % secs]


def compact_table(summary):
    """The README's table: one row per model, the figures the goals are about."""
    def sj(m):
        return "%.3f / %.3f" % tuple(m["hex_sj"]) if m and "hex_sj" in m else "-"
    rows = ["| model | size | medmesh hex share | medmesh min / mean hex SJ | medmesh elements | medmesh s | "
            "Gmsh tets elements | Gmsh tets s (in-process / process) | Gmsh split hex min / mean SJ | "
            "Gmsh split inverted | medmesh / Gmsh tets time |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in summary:
        m, t, h = r["medmesh"], r["gmsh_tet"], r["gmsh_hex"]
        ms, ts, tw = r["medmesh_seconds"], r["gmsh_tet_seconds"], r.get("gmsh_tet_process_seconds")
        rows.append("| %s | %g | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["model"], r["size"], "%.1f%%" % (100 * m["hex_share"]) if m else "failed", sj(m),
            m["elements"] if m else "-", "%.2f" % ms if ms else "-", t["elements"] if t else "failed",
            "%.2f / %.2f" % (ts, tw) if ts and tw else "-", sj(h), h["inverted"] if h else "-",
            "%.1fx / %.1fx" % (ms / ts, ms / tw) if ms and ts and tw else "-"))
    return "\n".join(rows)


def baseline_table(summary):
    """This build against the baseline build, model by model (same loop, same load)."""
    rows = ["| model | baseline s | medmesh s | speed-up | baseline / Gmsh tets (in-process) | "
            "medmesh / Gmsh tets (in-process) | same elements and hex share |",
            "|---|---:|---:|---:|---:|---:|---|"]
    for r in summary:
        if "baseline" not in r:
            continue
        m, b = r["medmesh"], r["baseline"]
        ms, bs, ts = r["medmesh_seconds"], r["baseline_seconds"], r["gmsh_tet_seconds"]
        same = "yes" if m and b and m["elements"] == b["elements"] and abs(m["hex_share"] - b["hex_share"]) < 1e-9 else "no"
        rows.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            r["model"], "%.2f" % bs if bs else "-", "%.2f" % ms if ms else "-", "%.2fx" % (bs / ms) if bs and ms else "-",
            "%.1fx" % (bs / ts) if bs and ts else "-", "%.1fx" % (ms / ts) if ms and ts else "-", same))
    return "\n".join(rows)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--table-from":
        summary = json.load(open(sys.argv[2]))
        print(compact_table(summary))
        if any("baseline" in r for r in summary):
            print("\n" + baseline_table(summary))
        return 0
    if len(sys.argv) > 1 and sys.argv[1] == "--gmsh-run":
        gmsh_run(sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5])
        return 0
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.normpath(os.path.join(here, "..", ".."))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="*")
    ap.add_argument("--medmesh", default=os.path.join(root, "build", "medmesh"))
    ap.add_argument("--baseline", default=None, help="another medmesh build to time in the same loop")
    ap.add_argument("--divisions", type=float, default=25)
    ap.add_argument("--repeat", type=int, default=1,
                    help="time medmesh (and --baseline) and Gmsh's tets N times, alternating; best of N each")
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--work", default=os.path.join(root, "out", "bench-mesh-vs-gmsh"))
    ap.add_argument("--out", default=os.path.join(root, "out", "bench-mesh-vs-gmsh.md"))
    a = ap.parse_args()
    models = a.models or sorted(glob.glob(os.path.join(root, "..", "shared", "models", "*.step")))
    os.makedirs(a.work, exist_ok=True)
    head = ["model", "size"]
    for who in ("medmesh", "Gmsh tets", "Gmsh all-hex (split)"):
        head += [who + " hex share", who + " min / mean hex SJ", who + " elements", who + " inverted",
                 who + " s"]
    head += ["time medmesh / Gmsh tets (in-process / whole process)"]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    summary = []
    for model in models:
        name = os.path.splitext(os.path.basename(model))[0]
        size = float("%.3g" % (diagonal(model) / a.divisions))
        base = os.path.join(a.work, name)
        # --repeat N: the timed runs alternate N times and each figure is the best of its N, so
        # that a slow spell of the machine weighs on all of them alike.
        bs = ms = ts = twall = None
        berr = merr = terr = None
        best = lambda old, new: new if old is None or (new is not None and new < old) else old
        for _ in range(max(1, a.repeat)):
            if a.baseline:
                b1, e = run_medmesh(a.baseline, model, size, base + "-baseline.msh", base + "-baseline.json", a.timeout)
                bs, berr = best(bs, b1), berr or e
            m1, e = run_medmesh(a.medmesh, model, size, base + "-medmesh.msh", base + "-medmesh.json", a.timeout)
            ms, merr = best(ms, m1), merr or e
            t1, w1, e = run_gmsh(model, size, "tet", base + "-gmsh-tet.msh", a.timeout)
            ts, twall, terr = best(ts, t1), best(twall, w1), terr or e
        hs, _, herr = run_gmsh(model, size, "hex", base + "-gmsh-hex.msh", a.timeout)
        mm = measure(base + "-medmesh.msh") if not merr else None
        tm = measure(base + "-gmsh-tet.msh") if not terr else None
        hm = measure(base + "-gmsh-hex.msh") if not herr else None
        ratio = "%.2fx / %.2fx" % (ms / ts, ms / twall) if ms and ts else "-"
        rows.append("| " + " | ".join([name, "%g" % size] + cell(mm, ms, merr) + cell(tm, ts, terr) +
                                     cell(hm, hs, herr) + [ratio]) + " |")
        summary.append({"model": name, "size": size, "medmesh": mm, "medmesh_seconds": ms, "gmsh_tet": tm,
                        "gmsh_tet_seconds": ts, "gmsh_tet_process_seconds": twall, "gmsh_hex": hm, "gmsh_hex_seconds": hs})
        if a.baseline:
            summary[-1]["baseline"] = measure(base + "-baseline.msh") if not berr else None
            summary[-1]["baseline_seconds"] = bs
        print(rows[-1], flush=True)
    open(a.out, "w").write("\n".join(rows) + "\n\n" + compact_table(summary) + "\n" +
                           ("\n" + baseline_table(summary) + "\n" if a.baseline else ""))
    json.dump(summary, open(os.path.splitext(a.out)[0] + ".json", "w"), indent=1)
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
