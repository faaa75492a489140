#!/usr/bin/env bash
# Commands under attack (issue 41), between processes in a private network namespace (multicast on
# its loopback only; every flood bounded in rate and time): two winch-controller "robots" (simulated drives) with the same
# operator key and channel prefix on two LCM URLs, each with its own identity.
#   1. NONCE datagrams of an earlier run replayed every 5 ms: three signed moves are carried out and
#      cdpr-command says so (exit 0); fake unsigned nonces at 200 Hz: six stops and quick stops too.
#   2. B's nonce relayed onto A's URL and A's commands onto B's: the quick stop aimed at A stops A,
#      never B; an operator pinning the wrong controller is told whose nonces it heard (exit 3).
#   3. No controller running, a capture of a genuine exchange replayed: cdpr-command does not report
#      success (exit 3, the replayed answer named as such); a refusal never exits 0.
#      An operator's clock 1.5 s behind their last command (faketime): refused once, then carried out.
#   4. Two operators (alice: everything; bob: stop only, his clock 1.5 s behind) in an operators file:
#      bob's move refused, his stop taken; bob revoked on SIGHUP; a broken file keeps the keys; the
#      audit log whole after a SIGKILL; a FIFO as a key refused.
#   5. A flood of forged datagrams on both lanes with 20 stops in it; junk: the cost per datagram.
# Usage: command_attacks_test.sh BUILD_DIR SOURCE_DIR     (root: unshare -n)
set -euo pipefail
if [ "${1:-}" != --inside ]; then
  build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
  exec unshare -n bash "$0" --inside "$build" "$top"
fi
build=$2; top=$3
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo
work=$(mktemp -d)
cleanup() {
  kill $(jobs -p) 2>/dev/null || true
  [ -z "${CDPR_KEEP:-}" ] || cp -r "$work" "$CDPR_KEEP"
  rm -rf "$work"
}
trap cleanup EXIT
cdpr=$build/tools/cdpr
cmd=$build/tools/lcm/cdpr-command
wc=$build/targets/winch-controller/winch-controller
raw=$top/tests/lcm/lcm_raw.py
robot=$top/targets/robots/unibo-4cable.yaml
A='udpm://239.255.76.67:7667?ttl=0'
B='udpm://239.255.76.68:7668?ttl=0'
from=(--from 0.36 -0.82 -0.37 -0.35 0.51 0.12)
goal_a=(1.82 0.55 -0.37 0.38 -0.25 0)
goal_b=(0.36 -0.82 -0.37 -0.35 0.51 0.12)
rc=0
fail() { echo "FAIL: $*"; rc=1; }
"$cdpr" keygen --out "$work/alice.key" --name alice > /dev/null
"$cdpr" keygen --controller --out "$work/a.id" > /dev/null
"$cdpr" keygen --controller --out "$work/b.id" > /dev/null

# A robot: winch-controller (simulated drives) on URL with IDENTITY, taking alice's commands on
# CDPR_ (a fault holds it, as on the real robot); waits for its first nonce.
start_robot() {  # URL IDENTITY OUT
  "$wc" --robot "$robot" "${from[@]}" --duration 90 --no-realtime --enable-on-start --lcm-url "$1" \
    --command-key "$work/alice.key" --identity "$2" > "$3" 2>&1 &
  robot_pid=$!
  for _ in $(seq 40); do grep -q "^identity:" "$3" && break; sleep 0.25; done
  sleep 1.5
}
# alice's cdpr-command to the robot at URL pinned to IDENTITY; its output in OUT, its exit status echoed.
alice() {  # URL IDENTITY OUT ARGS...
  local url=$1 id=$2 out=$3; shift 3
  local status=0
  "$cmd" --lcm-url "$url" --prefix CDPR_ --key "$work/alice.key" --controller "$id.pub" --wait 5 "$@" > "$out" 2>&1 ||
    status=$?
  echo $status
}

# ---- 1. stale and fake nonces ----------------------------------------------------------------------
start_robot "$A" "$work/a.id" "$work/run1.out"
python3 "$raw" capture --channel CDPR_NONCE --group 239.255.76.67 --port 7667 --seconds 2.5 --out "$work/nonces.bin"
[ "$(alice "$A" "$work/a.id" "$work/s0.out" shutdown)" = 0 ] || fail "run 1 did not shut down: $(cat "$work/s0.out")"
wait "$robot_pid" || true
start_robot "$A" "$work/a.id" "$work/run2.out"
python3 "$raw" replay-all "$work/nonces.bin" --to 239.255.76.67 --port 7667 --every 5 --seconds 16 > /dev/null &
replayer=$!
sleep 1.5  # (python up and replaying before the first move)
moved=0
for k in 1 2 3; do
  if [ $((k % 2)) = 1 ]; then g=("${goal_a[@]}"); else g=("${goal_b[@]}"); fi
  s=$(alice "$A" "$work/a.id" "$work/m$k.out" move "${g[@]}")
  if [ "$s" = 0 ] && grep -q "move started" "$work/m$k.out"; then moved=$((moved + 1)); else
    fail "move $k under replayed nonces: exit $s: $(cat "$work/m$k.out")"; fi
  sleep 3
done
kill $replayer 2>/dev/null || true
echo "  replayed nonces every 5 ms: $moved of 3 signed moves carried out and reported"
python3 "$raw" random-nonces --channel CDPR_NONCE --to 239.255.76.67 --port 7667 --rate 200 --seconds 20 \
  --types "$build/host/lcm/gen/python" > /dev/null &
faker=$!
sleep 1.5  # (python up and faking before the first stop)
stopped=0
for c in stop quick-stop stop quick-stop stop quick-stop; do
  s=$(alice "$A" "$work/a.id" "$work/c.out" "$c")
  if [ "$s" = 0 ]; then stopped=$((stopped + 1)); else fail "$c under fake nonces: exit $s: $(cat "$work/c.out")"; fi
done
echo "  fake nonces at 200 Hz: $stopped of 6 stops and quick stops answered as carried out"
# A reset waits for a NONCE (a stop does not): it hears the fakes, says it ignored them, and is carried out.
s=$(alice "$A" "$work/a.id" "$work/r1.out" reset)
[ "$s" = 0 ] || fail "reset after the quick stops, under fake nonces: exit $s: $(cat "$work/r1.out")"
grep -q "unsigned nonces" "$work/r1.out" || fail "cdpr-command did not say it ignored unsigned nonces: $(cat "$work/r1.out")"
kill $faker 2>/dev/null || true
sleep 1
# A refusal never exits 0: a reset outside a fault.
s=$(alice "$A" "$work/a.id" "$work/r2.out" reset)
[ "$s" = 1 ] || fail "a reset outside a fault exited $s, not 1: $(cat "$work/r2.out")"
grep -q "not in a fault" "$work/r2.out" || fail "the refusal does not say why: $(cat "$work/r2.out")"

# The operator's clock 1.5 s behind their last command (faketime): the first try is refused as a
# replayed counter naming the last accepted one, the second goes above it and is carried out.
s=$(alice "$A" "$work/a.id" "$work/k1.out" stop)
[ "$s" = 0 ] || fail "a stop: exit $s: $(cat "$work/k1.out")"
s=0
faketime -f "-1.5s" "$cmd" --lcm-url "$A" --prefix CDPR_ --key "$work/alice.key" --controller "$work/a.id.pub" --wait 5 \
  quick-stop > "$work/k2.out" 2>&1 || s=$?
if [ "$s" = 0 ] && grep -q "replayed counter.*sent again with the controller's counter" "$work/k2.out"; then
  echo "  a clock 1.5 s behind: the quick stop refused once as a replayed counter, then carried out"
else
  fail "a quick stop from a clock 1.5 s behind: exit $s: $(cat "$work/k2.out")"
fi

# ---- 2. two robots, one key and prefix, a relay between their URLs -----------------------------------
start_robot "$B" "$work/b.id" "$work/b.out"
robot_b=$robot_pid
python3 "$raw" relay --group 239.255.76.68 --port 7668 --to 239.255.76.67 --port2 7667 --channel CDPR_NONCE \
  --every 5 --seconds 15 > /dev/null &
python3 "$raw" relay --group 239.255.76.67 --port 7667 --to 239.255.76.68 --port2 7668 \
  --channel CDPR_COMMAND,CDPR_STOP --seconds 15 > /dev/null &
sleep 2.5  # the relays up, and B's first nonce relayed
s=$(alice "$A" "$work/a.id" "$work/q.out" quick-stop)
[ "$s" = 0 ] || fail "the quick stop aimed at A: exit $s: $(cat "$work/q.out")"
s=$(alice "$A" "$work/a.id" "$work/q2.out" reset)  # waits for a NONCE: hears B's relayed ones
[ "$s" = 0 ] || fail "the reset of A: exit $s: $(cat "$work/q2.out")"
grep -q "nonces of another identity" "$work/q2.out" || fail "B's relayed nonces were not named as foreign: $(cat "$work/q2.out")"
grep -q "quick stop" "$work/run2.out" || fail "robot A did not quick-stop"
sleep 1
"$cmd" --lcm-url "$B" --prefix CDPR_ --key "$work/alice.key" --controller "$work/b.id.pub" --wait 3 shutdown \
  > "$work/bs.out" 2>&1 || fail "robot B's shutdown: $(cat "$work/bs.out")"
wait "$robot_b" || true
grep -q "quick stop" "$work/b.out" && fail "robot B quick-stopped from a command aimed at A"
grep -q "not authenticated" "$work/b.out" || fail "robot B did not refuse the relayed commands: $(grep -c . "$work/b.out")"
echo "  relay between two robots: A quick-stopped, B $(grep -c "not authenticated" "$work/b.out") refusals and no quick stop"

# ---- 3. a replayed answer with no controller running -------------------------------------------------
python3 "$raw" capture --channel CDPR_NONCE,CDPR_EVENTS --group 239.255.76.67 --port 7667 --seconds 4 \
  --out "$work/exchange.bin" &
capture=$!
sleep 1.5
alice "$A" "$work/a.id" "$work/x.out" stop > /dev/null
wait $capture
[ "$(alice "$A" "$work/a.id" "$work/s2.out" shutdown)" = 0 ] || fail "run 2 did not shut down: $(cat "$work/s2.out")"
wait "$robot_pid" || true
python3 "$raw" replay-all "$work/exchange.bin" --to 239.255.76.67 --port 7667 --every 2 --seconds 8 > /dev/null &
sleep 0.2
s=$(alice "$A" "$work/a.id" "$work/ghost.out" stop)
[ "$s" = 3 ] || fail "with no controller, a replayed exchange made cdpr-command exit $s: $(cat "$work/ghost.out")"
grep -q "replayed" "$work/ghost.out" || fail "the replayed answer was not named: $(cat "$work/ghost.out")"
echo "  no controller, a replayed exchange: exit $s ($(tail -1 "$work/ghost.out"))"
# ---- 4. one key per operator: permissions, a revocation on SIGHUP, the audit log after a SIGKILL -----
"$cdpr" keygen --out "$work/bob.key" --name bob > /dev/null
printf -- '- key: alice.key\n  may: [move, reset, shutdown, enable]\n- key: bob.key\n  may: []\n' > "$work/operators.yaml"
chmod 0640 "$work/operators.yaml"
"$wc" --robot "$robot" "${from[@]}" --duration 60 --no-realtime --enable-on-start --lcm-url "$A" \
  --operators "$work/operators.yaml" --identity "$work/a.id" --audit "$work/audit.log" > "$work/run3.out" 2>&1 &
wc3=$!
for _ in $(seq 40); do grep -q "^identity:" "$work/run3.out" && break; sleep 0.25; done
sleep 1.5
bob() {  # OUT ARGS...
  local out=$1; shift
  local status=0
  "$cmd" --lcm-url "$A" --prefix CDPR_ --key "$work/bob.key" --controller "$work/a.id.pub" --wait 5 "$@" > "$out" 2>&1 ||
    status=$?
  echo $status
}
s=$(bob "$work/b1.out" move "${goal_a[@]}")
[ "$s" = 1 ] && grep -q "not permitted: bob may stop only, not move" "$work/b1.out" ||
  fail "bob's move (stop only): exit $s: $(cat "$work/b1.out")"
s=$(alice "$A" "$work/a.id" "$work/a1.out" move "${goal_a[@]}")
[ "$s" = 0 ] || fail "alice's move: exit $s: $(cat "$work/a1.out")"
sleep 0.5
faked=(/usr/lib/*/faketime/libfaketime.so.1)
s=$(FAKETIME="-1.5s" LD_PRELOAD=${faked[0]} bob "$work/b2.out" stop)
# (a stop needs no permission; bob's clock 1.5 s behind alice's: his counter is his own)
[ "$s" = 0 ] && grep -q "stop" "$work/b2.out" || fail "bob's stop during alice's move: exit $s: $(cat "$work/b2.out")"
printf -- '- key: alice.key\n  may: [move, reset, shutdown, enable]\n' > "$work/operators.yaml"
kill -HUP $wc3
sleep 0.5
s=$(bob "$work/b3.out" stop)
[ "$s" = 1 ] && grep -q "unknown sender" "$work/b3.out" || fail "bob's stop after his revocation: exit $s: $(cat "$work/b3.out")"
grep -q "revoked: bob" "$work/audit.log" || fail "the audit log does not say bob was revoked"
# A broken operators file: the reload is refused and the keys stay (alice can still stop it).
printf -- '- key: alice.key\n  may: [fly]\n' > "$work/operators.yaml"
kill -HUP $wc3
sleep 0.5
grep -q "reload refused, the 1 keys stay as they were: .*unknown permission 'fly'" "$work/audit.log" ||
  fail "a broken operators file: $(grep reload "$work/audit.log")"
s=$(alice "$A" "$work/a.id" "$work/a2.out" stop)
[ "$s" = 0 ] || fail "alice's stop after a refused reload: exit $s: $(cat "$work/a2.out")"
kill -KILL $wc3
wait $wc3 2>/dev/null || true
lines=$(wc -l < "$work/audit.log")
[ "$(tail -c 1 "$work/audit.log" | od -An -c | tr -d ' ')" = '\n' ] || fail "the audit log ends in a torn line after SIGKILL"
whole=$(grep -cE '^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]{12}Z ' "$work/audit.log" || true)
[ "$whole" = "$lines" ] || fail "$((lines - whole)) of $lines audit lines are not whole"
grep -q "bob ([0-9a-f]*) MOVE #[0-9]*: refused: not permitted" "$work/audit.log" || fail "bob's refused move is not in the audit log"
grep -q "alice ([0-9a-f]*) MOVE #[0-9]*: taken" "$work/audit.log" || fail "alice's move is not in the audit log"
grep -q "answered by the controller: .*stop" "$work/audit.log" || fail "the controller's answer to bob's stop is not in the audit log"
echo "  operators: bob (stop only) refused a move, his stop taken, revoked on SIGHUP; audit log $lines whole lines after SIGKILL"
# ---- 5. a flood with stops in it: of 20 stops and quick stops, how many get through, and what the -----
# flood costs the controller per datagram (its CPU time over the flood's, less a quiet period's).
start_robot "$A" "$work/a.id" "$work/run4.out"
cpu() { awk '{ print $14 + $15 }' "/proc/$robot_pid/stat"; }
tck=$(getconf CLK_TCK)
c0=$(cpu); sleep 4; c1=$(cpu)
quiet=$((c1 - c0))
sender=$(sed -n 's/^  operator alice (sender \([0-9a-f]*\)).*/\1/p' "$work/run4.out")
[ -n "$sender" ] || fail "the controller did not name alice's sender id"
flooders=()
for lane in CDPR_COMMAND CDPR_STOP; do
  python3 "$raw" forged-flood --channel $lane --sender "$sender" --group 239.255.76.67 --port 7667 --rate 5000 \
    --seconds 8 --types "$build/host/lcm/gen/python" > "$work/flood-$lane.out" &
  flooders+=($!)
done
c0=$(cpu)
sleep 1
t0=$(date +%s%N)
through=0
for k in $(seq 10); do
  for c in quick-stop stop; do
    s=$(alice "$A" "$work/a.id" "$work/f.out" "$c")
    [ "$s" = 0 ] && through=$((through + 1))
  done
done
t1=$(date +%s%N)
wait "${flooders[@]}"
c1=$(cpu)
flooded=$(( $(cat "$work/flood-CDPR_COMMAND.out") + $(cat "$work/flood-CDPR_STOP.out") ))
echo "  flood: $flooded forged datagrams in 8 s on COMMAND and STOP (a known sender, the live nonce, fresh" \
  "counters, wrong MACs); $through of 20 stops and quick stops answered as carried out, in $(( (t1 - t0) / 1000000 )) ms"
awk -v busy=$((c1 - c0)) -v quiet=$quiet -v tck="$tck" -v n="$flooded" 'BEGIN {
  printf "  the controller: %.2f CPU s over the 8 s flood, %.2f quiet: %.1f us per forged datagram\n",
    busy / tck, quiet / tck * 2, (busy - 2 * quiet) / tck * 1e6 / n }'
[ "$through" = 20 ] || fail "only $through of 20 stops and quick stops got through the flood"
# The same for junk (malformed, refused before any cryptography): what LCM's receive path costs alone.
c0=$(cpu)
j0=$(date +%s%N)
python3 "$raw" junk --channel CDPR_COMMAND --to 239.255.76.67 --count 80000 --rate 10000 > /dev/null
j1=$(date +%s%N)
c1=$(cpu)
awk -v busy=$((c1 - c0)) -v quiet=$quiet -v tck="$tck" -v s=$(( (j1 - j0) / 1000000 )) 'BEGIN {
  printf "  80000 junk datagrams in %.1f s: %.1f us of the controller CPU each (LCM, the refusal count)\n",
    s / 1000.0, (busy - quiet * s / 4000.0) / tck * 1e6 / 80000 }'
"$cmd" --lcm-url "$A" --prefix CDPR_ --key "$work/alice.key" --controller "$work/a.id.pub" shutdown > /dev/null || true
wait "$robot_pid" || true
# A FIFO as a key: refused at once, never waited on.
mkfifo "$work/fifo.key"
s=0; timeout 5 "$cmd" --lcm-url "$A" --key "$work/fifo.key" --controller "$work/a.id.pub" stop > "$work/fifo.out" 2>&1 || s=$?
[ "$s" = 2 ] && grep -q "a FIFO, not a regular file" "$work/fifo.out" || fail "a FIFO as the key: exit $s: $(cat "$work/fifo.out")"
[ $rc = 0 ] && echo "command attacks: PASS" || echo "command attacks: FAIL"
exit $rc
