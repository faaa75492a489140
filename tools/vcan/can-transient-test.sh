#!/usr/bin/env bash
# Issue 20's transient path on a real kernel: winch-controller started before its CAN interface is
# there retries with a doubling wait (each said) and then exits 3 (transient: the unit restarts it),
# and goes on as soon as the interface comes up (created after 1.2 s, drives on it after that).
# Runs where vcan interfaces can be created: natively as root with SocketCAN, else inside the VM of
# tools/vcan/run-in-vm.sh (root in its own kernel). Usage: can-transient-test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
controller=$build/targets/winch-controller/winch-controller
drives=$build/targets/cdpr-drives/cdpr-drives
robot=$src/targets/robots/unibo-4cable.yaml
from=(0.36 -0.82 -0.37 -0.35 0.51 0.12)
work=$build/can-transient
if [ "${3:-}" != --inside ]; then
  mkdir -p "$work"
  exec "$src/tools/vcan/run-in-vm.sh" "$work" "$0" "$build" "$src" --inside
fi
where=${CDPR_INTEROP_WHERE:-natively}
fail() { echo "can transient: FAIL: $*"; exit 1; }
for ifc in vcan7 vcan8; do ip link del "$ifc" 2> /dev/null || true; done

# 1. The interface never comes: 5 attempts (0.5 + 1 + 2 + 4 s of waits), each said, then exit 3.
t0=$(date +%s.%N)
rc=0
"$controller" --robot "$robot" --can vcan7 --from "${from[@]}" --rate 20 --no-lcm --no-realtime --enable-on-start \
  --duration 1 > "$work/never.out" 2>&1 || rc=$?
t1=$(date +%s.%N)
cat "$work/never.out"
[ "$rc" = 3 ] || fail "the interface never up: exit $rc, not 3 (transient)"
retries=$(grep -c "transient: CAN interface vcan7" "$work/never.out" || true)
[ "$retries" = 4 ] || fail "4 retries should be said before the last attempt, $retries were"
elapsed=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
awk -v e="$elapsed" 'BEGIN { exit !(e >= 7.0) }' || fail "gave up after $elapsed s: the waits are 7.5 s"

# 2. The interface comes up 1.2 s after the start (an adapter plugged in, a driver loaded): the
#    retry finds it, the drives come up on it, the run goes on to its end (exit 0).
rc=0
"$controller" --robot "$robot" --can vcan8 --from "${from[@]}" --rate 20 --no-lcm --no-realtime --enable-on-start \
  --duration 3 > "$work/later.out" 2>&1 &
pid=$!
sleep 1.2
ip link add dev vcan8 type vcan
ip link set up vcan8
"$drives" --robot "$robot" --can vcan8 --from "${from[@]}" > "$work/drives.out" 2>&1 &
dpid=$!
wait "$pid" || rc=$?
kill "$dpid" 2> /dev/null || true
wait "$dpid" 2> /dev/null || true
ip link del vcan8
cat "$work/later.out"
[ "$rc" = 0 ] || fail "the interface up after 1.2 s: exit $rc, not 0"
grep -q "transient: CAN interface vcan8" "$work/later.out" || fail "the retry before the interface came is not said"
grep -q "master: enabling -> operational" "$work/later.out" || fail "the drives were not brought up after the retry"
echo "can transient: PASS (never up: exit 3 after $retries retries in $elapsed s; up after 1.2 s: $(grep -c 'transient' "$work/later.out") retry said, then operational; $where)"
