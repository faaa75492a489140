#!/usr/bin/env bash
# Interop (c): python-canopen's EDS/DCF parser reads every file the project writes without a
# warning: the simulated drive's EDS and the DCFs of `cdpr dcf` for the paper's robots, in the
# default and the packed PDO layout. Needs no CAN: runs natively, and says so.
# Usage: files-test.sh CDPR_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
cdpr=$1
top=$2
work=$3
python="$top/.venv/bin/python"
[ -x "$python" ] || { echo "interop files: FAIL: $python is missing (tools/scripts/setup.sh installs python-canopen there)"; exit 1; }
rm -rf "$work" && mkdir -p "$work"
echo "interop files: natively (parsing needs no CAN)"
for robot in unibo-4cable unibo-3cable unibo-2cable; do
  "$cdpr" dcf --robot "$top/targets/robots/$robot.yaml" --out "$work/$robot" > /dev/null
  "$cdpr" dcf --robot "$top/targets/robots/$robot.yaml" --out "$work/$robot-packed" --packed --rate 1000 > /dev/null
done
files=("$work"/*/*.eds "$work"/*/*.dcf)
[ ${#files[@]} -ge 19 ] || { echo "interop files: FAIL: expected 19 files, cdpr dcf wrote ${#files[@]}"; exit 1; }
"$python" "$top/tools/interop/check_files.py" "${files[@]}"
