#!/usr/bin/env bash
# The main job: the paper's Section VI in simulation, on the 4-cable prototype.
#  1. the model: natural frequencies along the path from ζs to ζe (Fig. 6) and the move planned with
#     the three laws, each simulated through the internal dynamics (cdpr path, cdpr plan);
#  2. the same move through the host simulation (cdpr-sim: the deployed controller, simulated CiA 402
#     drives, the elastic 6-DoF plant): STD_T-IS, and STD_{T+dT} and STD_T, which the planner refuses
#     for their tensions on elastic cables and --force runs anyway; per law the residual oscillation of e1, e2 measured on the
#     plant beside the generator's prediction, the minimum tensions and the slack events;
#  3. the analogue of Fig. 7 drawn from the plant's own logs (out/section6-plant.png), and the logs as
#     CSV (out/section6-<law>/) and as MCAP for Foxglove (out/section6-<law>.mcap).
# No hardware, and no network: LCM stays in the process (memq://); the logs are the program's own.
# It owns out/: a second run replaces its files (--overwrite), which the programs never do unasked.
# Usage: tools/scripts/run-main.sh [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
out="$top/out"
mkdir -p "$out"
robot="$top/targets/robots/unibo-4cable.yaml"
from="0.36 -0.82 -0.37 -0.35 0.51 0.12"
to="1.82 0.55 -0.37 0.38 -0.25 0"
python=/usr/bin/python3  # Debian's, with matplotlib (a pyenv python may come first on PATH)
export CDPR_LCM_PYTHON="$build/host/lcm/gen/python" CDPR_CLI="$build/tools/cdpr"

echo "== the model: frequencies along the path (Fig. 6) and the three laws through the internal dynamics"
"$build/tools/cdpr" path --robot "$robot" --from $from --to $to \
  --samples 101 --csv "$out/section6-path.csv" --plot "$out/section6-path.png"
echo
"$build/tools/cdpr" plan --robot "$robot" --from $from --to $to --T 1.5 --alpha 0.2 \
  --csv "$out/section6-plan.csv" --plot "$out/section6-plan.png"

echo
echo "== the host simulation: the controller, simulated drives and the elastic plant"
# Winch speed 2 m/s: STD_T's unshaped trapezoid peaks at 1.56 m/s of cable.
for law in is std-long std; do
  force=""
  # STD_T and STD_{T+dT} are refused for their tensions on the elastic cables; the plant shows why.
  [ "$law" != is ] && force="--force"
  echo
  echo "-- $law $force"
  "$build/targets/host-sim/cdpr-sim" --robot "$robot" --from $from --to $to --law "$law" $force --T 1.5 --alpha 0.2 \
    --max-cable-speed 2 --lcm-url memq:// --quiet --overwrite --log "$out/section6-$law.lcm" --json "$out/section6-$law.json" \
    | sed -n '/^move/,$p'
  "$python" "$top/tools/lcm/lcm_log.py" "$out/section6-$law.lcm" --csv "$out/section6-$law" > /dev/null
  # The same log for Foxglove (docs/foxglove.md): the robot in 3D, cables coloured by tension.
  "$python" "$top/tools/lcm/lcm_log.py" "$out/section6-$law.lcm" --mcap "$out/section6-$law.mcap" --robot "$robot" \
    --overwrite > /dev/null
done
"$python" "$top/tools/lcm/lcm_log.py" --laws "$out/section6-plant.png" \
  "$out/section6-is.lcm:STD_T-IS" "$out/section6-std-long.lcm:STD_T+dT (forced)" "$out/section6-std.lcm:STD_T (forced)" \
  --title "Section VI through the elastic plant (EA 1e5 N): free coordinates and tensions" --min-tension 1
echo
echo "results in $out: section6-path.png (Fig. 6), section6-plan.png (Fig. 7, the model), section6-plant.png (Fig. 7, the plant), logs, CSV and MCAP (Foxglove)"
