#!/usr/bin/env bash
# Interop (a), (b), (d): python-canopen 2.4.1 on the other side of a real vcan0, beside the project's
# programs (tools/interop/peer_test.py): natively where the kernel has SocketCAN, otherwise in the VM
# of tools/vcan/run-in-vm.sh (the host's root read-only over 9p: python, .venv and the build tree as
# they are). The output says which.
# Usage: peers-test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
top=$(cd "$2" && pwd)
work=$(mkdir -p "$3" && cd "$3" && pwd)
python="$top/.venv/bin/python"
[ -x "$python" ] || { echo "interop peers: FAIL: $python is missing (tools/scripts/setup.sh installs python-canopen there)"; exit 1; }
# Two drives: python-canopen's SDO server must answer the master within its SDO timeout (500 ms), and
# under TCG one python thread serving four nodes at once did not.
robot="$top/targets/robots/unibo-2cable.yaml"
# 10 Hz for winch-controller's run in (b): the master faults a drive after 3 SYNCs without its TPDO,
# and under TCG on a loaded 2-core host the VM (python and all) stalls for up to ~100 ms: at 25 Hz
# that lost the python LocalNodes' TPDOs; at 10 Hz 3 periods are 300 ms.
rate=10
rm -rf "$work/dcf" "$work/capture.log" "$work/controller.csv"
# The EDS both sides build their dictionaries from, and the DCFs of this run's master (its rate).
"$build/tools/cdpr" dcf --robot "$robot" --out "$work/dcf" --rate "$rate" > /dev/null
exec "$top/tools/vcan/run-in-vm.sh" "$work" "$python" "$top/tools/interop/peer_test.py" \
  --drives "$build/targets/cdpr-drives/cdpr-drives" --controller "$build/targets/winch-controller/winch-controller" \
  --robot "$robot" --dcf-dir "$work/dcf" --work "$work" --rate "$rate" --nodes 1 3 --cables 1 3 \
  --from 0.83 -0.54 -0.67 0 0 0 --to 0.9 -0.4 -0.6 0 0 0
