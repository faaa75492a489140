#!/usr/bin/env bash
# Real time as the unit grants it (issue 20): winch-controller run by an unprivileged user with no
# capability at all, only the unit's LimitRTPRIO and LimitMEMLOCK (prlimit, setpriv), gets SCHED_FIFO
# for its control thread alone and locks its memory. service_unit checks the unit itself; on a machine
# whose hard RLIMIT_RTPRIO is 0 and where root cannot raise it (this project's CI), the limits cannot
# be reproduced natively, so this runs where they can: natively as root with CAP_SYS_RESOURCE, else
# in the VM of tools/vcan/run-in-vm.sh (its own kernel, root in it), and says which.
# Usage: realtime_limits_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
work=$build/realtime-limits
if [ "${3:-}" != --inside ]; then
  mkdir -p "$work"
  # Uid 65534 runs a copy of the program and of the robot file in a directory anybody may enter: the
  # checkout may live where other users cannot (root's home directory is 0700).
  stage=$(mktemp -d "${TMPDIR:-/tmp}/cdpr-realtime.XXXXXX"); trap 'rm -rf "$stage"' EXIT
  chmod 0755 "$stage"
  install -m 0755 "$build/targets/winch-controller/winch-controller" "$stage/winch-controller"
  install -m 0644 "$src/targets/robots/unibo-4cable.yaml" "$stage/robot.yaml"
  if [ "$(id -u)" = 0 ] && prlimit --rtprio=95:95 -- true 2> /dev/null; then
    echo "realtime limits: root may raise RLIMIT_RTPRIO here: natively"
    "$0" "$build" "$src" --inside "$stage"; exit
  fi
  echo "realtime limits: root cannot raise RLIMIT_RTPRIO here (hard limit $(ulimit -Hr)): in the VM"
  "$src/tools/vcan/run-in-vm.sh" "$work" "$0" "$build" "$src" --inside "$stage"; exit
fi
stage=$4
controller=$stage/winch-controller
robot=$stage/robot.yaml

out=$work/run.out
rm -f "$out"
# The unit's limits (packaging/cdpr-winch-controller.service.in: LimitRTPRIO, LimitMEMLOCK=infinity),
# user nobody, every capability dropped, no new privileges.
rtprio=$(sed -n 's/^LimitRTPRIO=//p' "$src/packaging/cdpr-winch-controller.service.in")
[ -n "$rtprio" ] || { echo "FAIL: no LimitRTPRIO in the unit"; exit 1; }
prlimit --rtprio="$rtprio:$rtprio" --memlock=unlimited:unlimited -- \
  setpriv --reuid=65534 --regid=65534 --clear-groups --inh-caps=-all --bounding-set=-all --no-new-privs -- \
  "$controller" --robot "$robot" --no-lcm --enable-on-start --duration 120 > "$out" 2>&1 &
pid=$!
# Probed while it runs, then stopped by SIGTERM (a clean stop, exit 0): on a loaded host the VM's python
# can take seconds to start, so the probe waits for the controller instead of a fixed sleep.
for _ in $(seq 1 240); do grep -q "memory locked\|SCHED_FIFO" "$out" 2> /dev/null && break; sleep 0.25; done
# Each thread's policy while it runs: the control thread (the main one) alone SCHED_FIFO.
threads=$(python3 - "$pid" <<'PY'
import os, sys
pid = int(sys.argv[1])
rows = []
tids = os.listdir(f"/proc/{pid}/task") if os.path.isdir(f"/proc/{pid}/task") else []
for tid in sorted(int(t) for t in tids):
    try:
        fifo = os.sched_getscheduler(tid) == os.SCHED_FIFO
        uid = [l.split()[1] for l in open(f"/proc/{pid}/task/{tid}/status") if l.startswith("Uid:")][0]
        caps = [l.split()[1] for l in open(f"/proc/{pid}/task/{tid}/status") if l.startswith("CapEff:")][0]
    except (FileNotFoundError, ProcessLookupError):
        continue
    rows.append(f"{tid}:{'main' if tid == pid else 'other'}:{'FIFO' if fifo else 'OTHER'}:uid{uid}:cap{caps}")
print(" ".join(rows))
PY
)
kill -TERM "$pid" 2> /dev/null || true
rc=0; wait "$pid" || rc=$?
cat "$out"
echo "threads: $threads"
[ "$rc" = 0 ] || { echo "FAIL: winch-controller exited $rc"; exit 1; }
grep -q "SCHED_FIFO priority" "$out" && ! grep -q "SCHED_FIFO not permitted" "$out" ||
  { echo "FAIL: SCHED_FIFO not granted to an unprivileged user under LimitRTPRIO=$rtprio"; exit 1; }
grep -q "memory locked" "$out" || { echo "FAIL: mlockall not granted under LimitMEMLOCK=infinity"; exit 1; }
[[ "$threads" == *":main:FIFO:uid65534:cap0000000000000000"* ]] ||
  { echo "FAIL: the control thread is not SCHED_FIFO as uid 65534 without capabilities"; exit 1; }
[[ "$threads" != *":other:FIFO"* ]] || { echo "FAIL: a thread other than the control thread is SCHED_FIFO"; exit 1; }
others=$(grep -o ":other:" <<< "$threads" | wc -l)
echo "realtime limits: PASS (uid 65534, no capability, LimitRTPRIO=$rtprio: the control thread SCHED_FIFO, memory locked, $others other threads best effort, ${CDPR_INTEROP_WHERE:-natively})"
