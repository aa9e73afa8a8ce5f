#!/usr/bin/python3
"""Run medmesh medial / inspect / mesh on every part of parts.json (written by gen.py), check the
outputs independently (check.py: meshio + numpy) and write results.json and results.md in
$MEDMESH_SWEEP_DIR (default /tmp/medmesh-sweep). The binary is $MEDMESH (default build/medmesh of
this checkout).

Usage: /usr/bin/python3 run.py [name ...]   (no names: every part; results of earlier runs are kept)
"""
import json
import os
import subprocess
import sys
import time

import check

HERE = os.path.dirname(os.path.abspath(__file__))
MED = os.path.abspath(os.environ.get("MEDMESH", os.path.join(HERE, "..", "..", "..", "build", "medmesh")))
BASE = os.environ.get("MEDMESH_SWEEP_DIR", "/tmp/medmesh-sweep")
RUNS = os.path.join(BASE, "runs")
TIMEOUT = 300
VOL_TOL = 0.005


def fingerprint():
    """Short hash of the medmesh binary and its shared libraries (the build changed under us once)."""
    import glob
    import hashlib
    h = hashlib.sha256()
    for f in [MED] + sorted(glob.glob(os.path.join(os.path.dirname(MED), "libmedmesh_*.so"))):
        try:
            h.update(open(f, "rb").read())
        except OSError:
            pass
    return h.hexdigest()[:12]


def run(cmd, cwd, tag):
    """Run one command under `timeout 300`; return exit code, seconds, stderr's last line."""
    fp = fingerprint()
    t0 = time.time()
    p = subprocess.run(["timeout", str(TIMEOUT)] + cmd, cwd=cwd, capture_output=True, text=True)
    dt = time.time() - t0
    open(os.path.join(cwd, tag + ".stdout"), "w").write(p.stdout)
    open(os.path.join(cwd, tag + ".stderr"), "w").write(p.stderr)
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    rc = p.returncode
    status = "ok" if rc == 0 else ("timeout" if rc == 124 else (f"signal {-rc}" if rc < 0 else f"exit {rc}"))
    if rc > 128 and rc != 124:
        status = f"signal {rc - 128}"
    return {"cmd": " ".join(["timeout", str(TIMEOUT)] + cmd), "rc": rc, "status": status,
            "seconds": round(dt, 2), "stderr_last": lines[-1][:300] if lines else "",
            "stdout_len": len(p.stdout), "build": fp, "build_after": fingerprint()}


def medial_check(path):
    try:
        d = json.load(open(path))
    except Exception as e:  # noqa
        return {"load_error": str(e)[:200]}
    docs = d["solids"] if "solids" in d else [d]
    nf = sum(len(x.get("medial", {}).get("faces", [])) for x in docs)
    ne = sum(len(x.get("medial", {}).get("edges", [])) for x in docs)
    return {"solids": len(docs), "medial_faces": nf, "medial_edges": ne, "ok": (nf + ne) > 0}


def do_part(name, rec, size=None, extra=None, outdir=None):
    wd = outdir or os.path.join(RUNS, name)
    os.makedirs(wd, exist_ok=True)
    src = rec["file"]
    r = {"name": name, "kind": rec["kind"], "format": rec["format"], "file": src,
         "expected_volume": rec["expected_volume"], "diagonal": rec["diagonal"]}
    if outdir is None:
        r["medial"] = run([MED, "medial", src, "-o", "medial.json", "--summary"], wd, "medial")
        if r["medial"]["rc"] == 0:
            r["medial"]["check"] = medial_check(os.path.join(wd, "medial.json"))
            try:
                r["medial"]["summary"] = {k: v for k, v in json.loads(open(os.path.join(wd, "medial.stdout")).read()).items()
                                          if k != "seconds"}
            except Exception as e:  # noqa
                r["medial"]["summary_error"] = str(e)[:200]
        r["inspect"] = run([MED, "inspect", src], wd, "inspect")
    h = size if size is not None else rec["diagonal"] / 25.0
    r["size"] = h
    for f in ("out.msh", "out.vtu", "out.inp", "report.json"):
        if os.path.exists(os.path.join(wd, f)):
            os.remove(os.path.join(wd, f))
    cmd = [MED, "mesh", src, "--size", repr(h), "-o", "out.msh", "--vtu", "out.vtu",
           "--inp", "out.inp", "--report", "report.json"] + (extra or [])
    r["mesh"] = run(cmd, wd, "mesh")
    m = r["mesh"]
    if m["rc"] == 0:
        try:
            rep = json.load(open(os.path.join(wd, "report.json")))
            m["hex_share"] = rep.get("volume", {}).get("hex_share")
            m["report_rel_error"] = rep.get("volume", {}).get("relative_error")
            m["report_cells"] = rep.get("cells")
            m["schemes"] = [s.get("scheme") for s in rep.get("solids", [])]
            m["min_scaled_jacobian"] = min((q.get("min_scaled_jacobian", 9) for q in rep.get("quality", {}).values()), default=None)
        except Exception as e:  # noqa
            m["report_error"] = str(e)[:200]
        m["files"] = {}
        issues = []
        V = rec["expected_volume"]
        for fmt in ("msh", "vtu", "inp"):
            c = check.check_file(os.path.join(wd, "out." + fmt), fmt)
            if "volume" in c:
                c["rel_error"] = (c["volume"] - V) / V
            m["files"][fmt] = c
            if "load_error" in c:
                issues.append(f"{fmt}: meshio cannot read ({c['load_error'][:80]})")
                continue
            if abs(c["rel_error"]) > VOL_TOL:
                issues.append(f"{fmt}: volume error {100 * c['rel_error']:+.3f}%")
            if c["non_positive"]:
                issues.append(f"{fmt}: {c['non_positive']} elements with non-positive volume")
            if not c["cells"]:
                issues.append(f"{fmt}: no 3D cells")
        def norm(f):
            c = dict(m["files"][f].get("cells", {}))
            if f == "inp" and c:  # the .inp writes pyramids as collapsed C3D8 bricks (documented)
                pass
            else:
                c["hexahedron"] = c.get("hexahedron", 0) + c.pop("pyramid", 0)
            return json.dumps({k: v for k, v in c.items() if v}, sort_keys=True)
        cc = [norm(f) for f in ("msh", "vtu", "inp") if "cells" in m["files"][f]]
        if len(set(cc)) > 1:
            issues.append("cell counts differ between formats: " + "; ".join(cc))
        m["issues"] = issues
        ok = [m["files"][f] for f in ("msh", "vtu", "inp") if "rel_error" in m["files"][f]]
        m["volume_rel_error"] = ok[0]["rel_error"] if ok else None
    return r


def defects(r):
    d = []
    for step in ("medial", "inspect", "mesh"):
        s = r.get(step)
        if not s:
            continue
        if s["rc"] != 0:
            d.append(f"{step}: {s['status']} ({s['stderr_last'][:120]})")
    if r.get("medial", {}).get("check") and not r["medial"]["check"].get("ok"):
        d.append(f"medial: json check failed {r['medial']['check']}")
    d += ["mesh: " + i for i in r.get("mesh", {}).get("issues", [])]
    return d


def fmt_pct(x):
    return "" if x is None else f"{100 * x:+.3f}%"


def write_md(res):
    L = ["# medmesh robustness sweep results", "",
         "size = bbox diagonal / 25; volume error = (mesh volume from .msh nodes − expected) / expected;",
         "expected = OCC getMass of the written solid(s) (for STL: volume enclosed by the STL triangles).", "",
         "| name | kind | fmt | medial rc / s | inspect rc / s | mesh rc / s | hex share | vol err (msh/vtu/inp) | min SJ | cells | notes |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in res.items():
        me, ins, ms = r["medial"], r["inspect"], r["mesh"]
        errs = "/".join(fmt_pct(ms.get("files", {}).get(f, {}).get("rel_error")) or "-" for f in ("msh", "vtu", "inp")) if ms["rc"] == 0 else ""
        hs = "" if ms.get("hex_share") is None else f"{ms['hex_share']:.3f}"
        cells = ms.get("report_cells") or ""
        if cells:
            cells = ",".join(f"{k[:3]}{v}" for k, v in cells.items())
        notes = "; ".join(defects(r))
        sj = "" if ms.get("min_scaled_jacobian") is None else f"{ms['min_scaled_jacobian']:.3f}"
        L.append(f"| {name} | {r['kind']} | {r['format']} | {me['rc']} / {me['seconds']} | {ins['rc']} / {ins['seconds']} | "
                 f"{ms['rc']} / {ms['seconds']} | {hs} | {errs} | {sj} | {cells} | {notes} |")
    import collections
    builds = collections.Counter(r[s]["build"] for r in res.values() for s in ("medial", "inspect", "mesh") if "build" in r.get(s, {}))
    L += ["", "Builds of " + MED + " (sha256 prefix of binary + libmedmesh_*.so) used by these calls: "
          + ", ".join(f"{b} x{n}" for b, n in builds.items()), "", "## Defects (this sweep)", ""]
    for name, r in res.items():
        for d in defects(r):
            L.append(f"- **{name}**: {d}")
    sz = os.path.join(BASE, "sizes.json")
    if os.path.exists(sz):
        S = json.load(open(sz))
        L += ["", f"## Extra mesh-only sweep at --size diag/12 and diag/50 (sizes.json, {len(S)} runs)", ""]
        bad = [(k, defects(r)) for k, r in S.items() if defects(r)]
        L += [f"- **{k}** (build {S[k]['mesh']['build']}): " + "; ".join(d) for k, d in bad] or ["- no defects"]
    open(os.path.join(BASE, "results.md"), "w").write("\n".join(L) + "\n")


def main():
    parts = json.load(open(os.path.join(BASE, "parts.json")))
    if sys.argv[1:] == ["--md"]:  # rewrite results.md from results.json
        write_md(json.load(open(os.path.join(BASE, "results.json"))))
        return
    names = sys.argv[1:] or list(parts)
    out = os.path.join(BASE, "results.json")
    res = json.load(open(out)) if os.path.exists(out) else {}
    for n in names:
        t0 = time.time()
        r = do_part(n, parts[n])
        res[n] = r
        print(f"{n:28s} medial {r['medial']['status']:8s} {r['medial']['seconds']:7.2f}s  inspect {r['inspect']['status']:8s} "
              f"mesh {r['mesh']['status']:8s} {r['mesh']['seconds']:7.2f}s hex={r['mesh'].get('hex_share')} "
              f"verr={fmt_pct(r['mesh'].get('volume_rel_error'))} | {'; '.join(defects(r))}", flush=True)
        ordered = {k: res[k] for k in parts if k in res}
        json.dump(ordered, open(out, "w"), indent=1)
        write_md(ordered)


if __name__ == "__main__":
    main()
