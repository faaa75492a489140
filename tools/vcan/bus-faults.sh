#!/usr/bin/env bash
# The fault table of docs/control-and-bus.md as CTest tests, with one VM boot for all its rows:
#   bus-faults.sh run BUILD_DIR SOURCE_DIR   the fixture: every row in one VM (tools/vcan/run-in-vm.sh),
#                                            each row's checks into BUILD_DIR/vcan-faults/results/ROW.txt
#   bus-faults.sh row BUILD_DIR ROW          one row's verdict: its checks printed, exit 0 on PASS
set -euo pipefail
mode=${1:?usage: bus-faults.sh run|row BUILD_DIR SOURCE_DIR|ROW}
build=${2:?build directory}
work="$build/vcan-faults"
results="$work/results"
case "$mode" in
  run)
    src=${3:?source directory}
    rm -rf "$results" && mkdir -p "$results"
    exec "$src/tools/vcan/run-in-vm.sh" "$work" python3 "$src/tools/vcan/bus-faults-test.py" \
      --drives "$build/targets/cdpr-drives/cdpr-drives" --controller "$build/targets/winch-controller/winch-controller" \
      --injector "$build/tools/cdpr-bus-faults" --robot "$src/targets/robots/unibo-4cable.yaml" \
      --work "$work/run" --results "$results" ${CDPR_BUS_FAULT_ROWS:+--rows "$CDPR_BUS_FAULT_ROWS"} \
      --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 0.56 -0.67 -0.37 -0.35 0.51 0.12 ;;
  row)
    name=${3:?row name}
    file="$results/$name.txt"
    [ -f "$file" ] || { echo "FAIL: no result for row $name (the fixture vcan_bus_faults did not run it)"; exit 1; }
    cat "$file"
    [ "$(tail -n 1 "$file")" = PASS ] ;;
  *) echo "usage: bus-faults.sh run|row ..."; exit 2 ;;
esac
