#!/usr/bin/env bash
# Runs `medmesh subdivide` on every shared model (../shared/models/*.step, or the folder given) and
# prints one line per model: kernels, sweep kernels, hex share of the volume, relative volume error,
# cuts applied/planned, seconds; fails if a model fails or its kernels do not sum to its volume.
# Usage: scripts/decompose_models.sh [BUILD_DIR] [MODELS_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
models=${2:-$here/../shared/models}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
printf '%-32s %7s %6s %9s %10s %9s %7s\n' model kernels sweep hex_share vol_error cuts seconds
for m in "$models"/*.step; do
  name=$(basename "$m" .step)
  start=$(date +%s.%N)
  if ! "$build/medmesh" subdivide "$m" -o "$out/$name.step" --report "$out/$name.json" --quiet 2>"$out/$name.err"; then
    printf '%-32s FAILED: %s\n' "$name" "$(head -1 "$out/$name.err")"
    status=1
    continue
  fi
  end=$(date +%s.%N)
  /usr/bin/python3 - "$out/$name.json" "$name" "$start" "$end" <<'PY' || status=1
import json, sys
r = json.load(open(sys.argv[1]))
k = r["kernels"]
sweeps = sum(1 for x in k if x["scheme"] == "sweep")
c = r["cuts"]
print("%-32s %7d %6d %8.1f%% %10.2e %4d/%-4d %7.1f%s" % (sys.argv[2], len(k), sweeps, 100 * r["hex_share"],
      r["volume_error"], c["applied"], c["planned"], float(sys.argv[4]) - float(sys.argv[3]),
      ("  (one tet kernel: " + r["fallback_reason"] + ")") if r["fallback_reason"] else ""))
sys.exit(0 if r["volume_error"] <= 1e-6 else 1)
PY
done
exit $status
