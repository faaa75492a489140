#!/usr/bin/env bash
# The main job until the host simulation exists: the paper's Section VI on the 4-cable prototype.
#  1. natural frequencies along the path from ζs to ζe (the analogue of Fig. 6);
#  2. the move planned with the three laws STD_T, STD_T-IS and STD_{T+ΔT}, each simulated through
#     the internal dynamics: residual oscillation after arrival, minimum predicted cable tension,
#     and the free coordinates over time (the analogue of Fig. 7).
# Results in out/. Usage: tools/scripts/run-main.sh [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
mkdir -p "$top/out"
robot="$top/targets/robots/unibo-4cable.yaml"
from="0.36 -0.82 -0.37 -0.35 0.51 0.12"
to="1.82 0.55 -0.37 0.38 -0.25 0"
"$build/tools/cdpr" path --robot "$robot" --from $from --to $to \
  --samples 101 --csv "$top/out/section6-path.csv" --plot "$top/out/section6-path.png"
echo
"$build/tools/cdpr" plan --robot "$robot" --from $from --to $to --T 1.5 --alpha 0.2 \
  --csv "$top/out/section6-plan.csv" --plot "$top/out/section6-plan.png"
