#!/usr/bin/env bash
# LCM between processes over UDP multicast, inside a private network namespace whose loopback alone
# carries multicast (nothing leaves the machine): cdpr-sim in real time publishing, Debian's
# lcm-logger recording in a second process, cdpr-command sending a goal (accepted and run) and a bad
# one (refused with its reason) from a third; the recording must hold every channel at its rate.
# Usage: processes_test.sh BUILD_DIR SOURCE_DIR      (root or user namespaces needed: unshare -n)
set -euo pipefail
if [ "${1:-}" != --inside ]; then
  build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
  command -v unshare >/dev/null || { echo "FAIL: unshare is missing (util-linux)"; exit 1; }
  exec unshare -n bash -c 'ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && exec "$0" --inside "$1" "$2"' \
    "$0" "$build" "$top"
fi
build=$2; top=$3
echo "lcm processes: inside a private network namespace (unshare -n; multicast on its loopback only)"
url='udpm://239.255.76.67:7667?ttl=0'
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
python=/usr/bin/python3
/usr/bin/lcm-logger -f --lcm-url="$url" "$work/traffic.lcm" > "$work/logger.out" 2>&1 &
logger=$!
"$build/targets/host-sim/cdpr-sim" --robot "$top/targets/robots/unibo-4cable.yaml" --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 \
  --max-cable-speed 2 --duration 10 --realtime --lcm-url "$url" --quiet --json "$work/sim.json" > "$work/sim.out" 2>&1 &
sim=$!
# The simulation listens once its drives are up (about 1 s): until it answers, ask again (a command
# sent before it subscribed is simply not heard; one it heard is always answered).
goal="no answer"
for _ in 1 2 3 4 5 6; do
  sleep 1
  goal=$("$build/tools/lcm/cdpr-command" --lcm-url "$url" --wait 2 move 1.82 0.55 -0.37 0.38 -0.25 0) && break
done
echo "$goal" | sed 's/^/  goal: /'
sleep 0.3
bad=$("$build/tools/lcm/cdpr-command" --lcm-url "$url" --wait 4 move 1.82 0.55 -0.37 0.38 -0.25 0 --shaper zvx || true)
echo "$bad" | sed 's/^/  bad goal: /'
rc=0
wait $sim || { echo "FAIL: cdpr-sim exited $?"; cat "$work/sim.out"; rc=1; }
sleep 0.3
kill -INT $logger; wait $logger 2>/dev/null || true
case "$goal" in *"plan: is"*accepted*) ;; *) echo "FAIL: the goal was not planned and accepted"; rc=1 ;; esac
case "$goal" in *"move started"*) ;; *) echo "FAIL: the move did not start"; rc=1 ;; esac
case "$bad" in *"unknown shaper 'zvx'"*) ;; *) echo "FAIL: the bad goal was not refused with its reason"; rc=1 ;; esac
summary=$(CDPR_LCM_PYTHON="$build/host/lcm/gen/python" "$python" "$top/tools/lcm/lcm_log.py" "$work/traffic.lcm" --summary)
echo "$summary" | sed 's/^/  recorded by lcm-logger: /'
# Every channel, at its rate (the recording spans ~10 s of real time).
check_rate() {  # CHANNEL MIN_HZ MAX_HZ
  local hz
  hz=$(echo "$summary" | awk -v c="$1" '$1 == c { print $(NF - 1) }')
  [ -n "$hz" ] || { echo "FAIL: nothing on $1"; rc=1; return; }
  awk -v h="$hz" -v lo="$2" -v hi="$3" 'BEGIN { exit !(h >= lo && h <= hi) }' || { echo "FAIL: $1 at $hz Hz, not in [$2, $3]"; rc=1; }
}
check_rate CDPR_SIM_SETPOINT 80 120
check_rate CDPR_SIM_DRIVES 80 120
check_rate CDPR_SIM_PLANT 80 120
check_rate CDPR_SIM_MODAL 8 12
check_rate CDPR_SIM_BUS 0.8 1.2
for c in CDPR_SIM_EVENTS CDPR_SIM_PLAN CDPR_SIM_COMMAND; do
  grep -q "^$c " <<<"$summary" || { echo "FAIL: nothing on $c"; rc=1; }
done
status=$("$python" -c "import json, sys; print(json.load(open(sys.argv[1]))['status'])" "$work/sim.json")
[ "$status" = ok ] || { echo "FAIL: the simulation ended with status '$status'"; rc=1; }

# winch-controller on the same network (channels CDPR_*): a goal over LCM, signed with the
# operator's key, run on its simulated drives, then a SHUTDOWN command ends it long before its
# --duration.
"$build/tools/cdpr" keygen --out "$work/operator.key" > /dev/null
"$build/tools/cdpr" keygen --controller --out "$work/ctl.id" > /dev/null
"$build/targets/winch-controller/winch-controller" --robot "$top/targets/robots/unibo-4cable.yaml" \
  --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --no-realtime --duration 30 --lcm-url "$url" \
  --command-key "$work/operator.key" --identity "$work/ctl.id" > "$work/wc.out" 2>&1 &
wc=$!
# The drives wait for an authenticated ENABLE (no --enable-on-start): sent first.
enabled="no answer"
for _ in 1 2 3 4 5 6; do
  sleep 1
  enabled=$("$build/tools/lcm/cdpr-command" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" --controller "$work/ctl.id.pub" --wait 1 enable) && break
done
echo "$enabled" | sed 's/^/  winch-controller enable: /'
case "$enabled" in *"ENABLE command"*) ;; *) echo "FAIL: winch-controller did not take the ENABLE command"; rc=1 ;; esac
wc_goal="no answer"
for _ in 1 2 3 4 5 6; do
  sleep 1
  wc_goal=$("$build/tools/lcm/cdpr-command" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" --controller "$work/ctl.id.pub" --wait 2 move 1.82 0.55 -0.37 0.38 -0.25 0) && break
done
echo "$wc_goal" | sed 's/^/  winch-controller goal: /'
case "$wc_goal" in *"move started"*) ;; *) echo "FAIL: winch-controller did not start the goal sent over LCM"; rc=1 ;; esac
# The move (2.4 s) completes: waited for, not slept for (a loaded machine slows the move: the trajectory
# clock is the cycle count, and a late cycle slows it rather than doubling a winch step).
for _ in $(seq 1 120); do
  grep -q "move complete after" "$work/wc.out" && break
  sleep 0.25
done
"$build/tools/lcm/cdpr-command" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" --controller "$work/ctl.id.pub" shutdown
started=$(date +%s)
wait $wc; wc_rc=$?
sed 's/^/  winch-controller: /' "$work/wc.out" | grep -E "move complete|shutdown|stopped"
[ $wc_rc = 0 ] || { echo "FAIL: winch-controller exited $wc_rc"; cat "$work/wc.out"; rc=1; }
grep -q "1 moves completed (0 given, 1 by command)" "$work/wc.out" || { echo "FAIL: winch-controller's summary"; rc=1; }
grep -q "shutdown command: the drives are disabled" "$work/wc.out" || { echo "FAIL: no shutdown by command"; rc=1; }
[ $(( $(date +%s) - started )) -lt 5 ] || { echo "FAIL: winch-controller did not end on the SHUTDOWN command"; rc=1; }
[ $rc = 0 ] && echo "lcm processes: PASS (cdpr-sim, lcm-logger, cdpr-command, winch-controller; every channel at its rate; goals run over LCM, a bad one refused, a shutdown obeyed)" || echo "lcm processes: FAIL"
exit $rc
