#!/usr/bin/python3
"""Compares two results.json of run.py (before, after): prints each part whose mesh hex share or
status changed, flagged with !! where the later run has a failure, an inverted element, a volume
error over 0.5% or less hex share; then every medial or inspect run that did not succeed.

Usage: /usr/bin/python3 compare.py BEFORE.json AFTER.json
"""
import json
import sys

a = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
for k in sorted(a):
    ma, mb = a[k].get("mesh", {}), b.get(k, {}).get("mesh", {})
    if not mb:
        continue
    ha, hb = ma.get("hex_share"), mb.get("hex_share")
    ea, eb = ma.get("report_rel_error"), mb.get("report_rel_error")
    np_b = mb.get("files", {}).get("msh", {}).get("non_positive")
    pct = lambda x, d: x if x is None else round(100 * x, d)
    line = (f"{k:28s} {ma.get('status')}->{mb.get('status')} hex {pct(ha, 1)}->{pct(hb, 1)} err% {pct(ea, 3)}->{pct(eb, 3)} "
            f"nonpos {np_b} cells {ma.get('report_cells')}->{mb.get('report_cells')} t {ma.get('seconds')}->{mb.get('seconds')}")
    flag = (mb.get("status") != "ok") or (np_b not in (0, None)) or (eb is not None and abs(eb) > 0.005) or \
           (ha is not None and hb is not None and hb < ha - 0.01)
    if ha != hb or flag or ma.get("report_cells") != mb.get("report_cells"):
        print(("!! " if flag else "   ") + line)
for k in sorted(b):
    for c in ("medial", "inspect"):
        if b[k].get(c, {}).get("status") not in ("ok", None):
            print("!!", k, c, b[k][c]["status"])
