#!/usr/bin/env bash
# The main job until the host simulation exists: natural frequencies along the paper's Section VI
# path on the 4-cable prototype (the analogue of its Fig. 6), with a PNG plot.
# Usage: tools/scripts/run-main.sh [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
mkdir -p "$top/out"
"$build/tools/cdpr" path --robot "$top/targets/robots/unibo-4cable.yaml" \
  --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 \
  --samples 101 --csv "$top/out/section6-path.csv" --plot "$top/out/section6-path.png"
