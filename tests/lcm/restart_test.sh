#!/usr/bin/env bash
# A restart never re-arms the robot (issue 20): winch-controller (simulated drives) as the service
# runs it, with the operator's key, in a private network namespace, each state said in its output:
#   - no --enable-on-start: the drives stay disabled (0 cycles enabled) until an authenticated ENABLE;
#     a goal before it is refused; a second ENABLE is refused; an ENABLE signed with another key moves
#     nothing;
#   - a commanded SHUTDOWN exits 0 even after refusals; a SHUTDOWN before any ENABLE exits 0 too;
#   - a fault (QUICK_STOP) then SIGTERM exits 1; the program started again (as systemd would) keeps
#     the drives disabled;
#   - exit 2 for a bad configuration (no way to enable: --no-lcm without --enable-on-start);
#   - exit 3 after the in-process retries when the network never comes up (lo down: LCM cannot
#     open), and a run that goes on once it does come up during the retries.
# Usage: restart_test.sh BUILD_DIR SOURCE_DIR     (root: unshare -n)
set -euo pipefail
if [ "${1:-}" != --inside ]; then
  build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
  exec unshare -n bash "$0" --inside "$build" "$top"
fi
build=$2; top=$3
work=$(mktemp -d)
cleanup() { kill $(jobs -p) 2> /dev/null || true; [ -z "${CDPR_KEEP:-}" ] || cp -r "$work" "$CDPR_KEEP"; rm -rf "$work"; }
trap cleanup EXIT
net_up() { ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo 2> /dev/null || true; }
url='udpm://239.255.76.67:7667?ttl=0'
wc_bin="$build/targets/winch-controller/winch-controller"
cmd="$build/tools/lcm/cdpr-command"
robot="$top/targets/robots/unibo-4cable.yaml"
from=(--from 0.36 -0.82 -0.37 -0.35 0.51 0.12)
goal=(1.82 0.55 -0.37 0.38 -0.25 0)
rc=0
fail() { echo "FAIL: $*"; rc=1; }
has() { grep -q -- "$1" "$2"; }
"$build/tools/cdpr" keygen --out "$work/operator.key" > /dev/null
"$build/tools/cdpr" keygen --out "$work/other.key" > /dev/null
"$build/tools/cdpr" keygen --controller --out "$work/ctl.id" > /dev/null
send() { "$cmd" --lcm-url "$url" --prefix CDPR_ --controller "$work/ctl.id.pub" "$@"; }

start_wc() {  # OUT [extra options]
  local out=$1; shift
  "$wc_bin" --robot "$robot" "${from[@]}" --no-realtime --duration 30 --lcm-url "$url" \
    --command-key "$work/operator.key" --identity "$work/ctl.id" "$@" > "$out" 2>&1 &
  wc=$!
  for _ in $(seq 40); do has "commands: authenticated" "$out" && break; sleep 0.25; done
  sleep 1.2  # the first nonce out
}
finish_wc() {  # OUT -> exit status in wc_rc
  local t0; t0=$(date +%s)
  set +e; wait "$wc"; wc_rc=$?; set -e
  [ $(( $(date +%s) - t0 )) -lt 10 ] || fail "winch-controller took over 10 s to end"
}
summary() { grep -o "drives enabled during [0-9]*" "$1" | grep -o "[0-9]*$" || echo none; }

net_up
# ---- 1. started: disabled until ENABLE; refusals; ENABLE; SHUTDOWN exits 0 ---------------------------
start_wc "$work/a.out"
has "drives: disabled until an authenticated ENABLE" "$work/a.out" || fail "the start does not say the drives wait for ENABLE"
answer=$(send --key "$work/operator.key" --wait 2 move "${goal[@]}" || true)
echo "  a goal before ENABLE: $(head -n 1 <<< "$answer")"
[[ "$answer" == *refused* ]] || fail "a goal before ENABLE was not refused: $answer"
send --key "$work/other.key" enable || true   # another key: refused, nothing enabled
sleep 1
answer=$(send --key "$work/operator.key" --wait 2 enable || true)
echo "  ENABLE: $(head -n 1 <<< "$answer")"
[[ "$answer" == *"ENABLE command"* ]] || fail "ENABLE not taken: $answer"
sleep 1.5
answer=$(send --key "$work/operator.key" --wait 2 enable || true)
echo "  a second ENABLE: $(head -n 1 <<< "$answer")"
[[ "$answer" == *"already brought up"* ]] || fail "a second ENABLE was not refused: $answer"
answer=$(send --key "$work/operator.key" --wait 3 move "${goal[@]}" || true)
[[ "$answer" == *"move started"* ]] || fail "a goal after ENABLE did not start: $answer"
sleep 3
send --key "$work/operator.key" shutdown
finish_wc "$work/a.out"
echo "  after refusals, SHUTDOWN: exit $wc_rc; $(grep -E '^exit' "$work/a.out")"
[ "$wc_rc" = 0 ] || { fail "a commanded SHUTDOWN after refusals exited $wc_rc"; cat "$work/a.out"; }
has "not authenticated: unknown sender" "$work/a.out" || fail "the other key's ENABLE was not refused by name"
has "1 moves completed" "$work/a.out" || fail "the move after ENABLE did not complete"

# ---- 2. SHUTDOWN before any ENABLE: exit 0, never enabled ---------------------------------------------
start_wc "$work/b.out"
send --key "$work/operator.key" shutdown
finish_wc "$work/b.out"
echo "  SHUTDOWN before ENABLE: exit $wc_rc, drives enabled during $(summary "$work/b.out") cycles"
[ "$wc_rc" = 0 ] || fail "SHUTDOWN before ENABLE exited $wc_rc"
[ "$(summary "$work/b.out")" = 0 ] || fail "the drives were enabled without ENABLE"
has "the drives were never enabled" "$work/b.out" || fail "no line says the drives were never enabled"

# ---- 3. a fault, exit 1, the restart keeps the drives disabled ----------------------------------------
start_wc "$work/c.out" --enable-on-start
send --key "$work/operator.key" quick-stop
sleep 1
kill -TERM "$wc"
finish_wc "$work/c.out"
echo "  a fault then SIGTERM: exit $wc_rc; $(grep -E '^exit' "$work/c.out")"
[ "$wc_rc" = 1 ] || fail "a run with a fault exited $wc_rc, not 1"
start_wc "$work/d.out"   # what systemd starts after RestartSec: the same options, no --enable-on-start
sleep 2
kill -TERM "$wc"
finish_wc "$work/d.out"
echo "  restarted: exit $wc_rc, drives enabled during $(summary "$work/d.out") cycles"
[ "$(summary "$work/d.out")" = 0 ] || fail "the restart enabled the drives by itself"
[ "$wc_rc" = 0 ] || fail "the restart held disabled and ended on SIGTERM with $wc_rc"

# ---- 4. a bad configuration: exit 2 --------------------------------------------------------------------
set +e; "$wc_bin" --robot "$robot" --no-lcm --no-realtime --duration 1 > "$work/e.out" 2>&1; e_rc=$?; set -e
echo "  --no-lcm without --enable-on-start: exit $e_rc: $(head -n 1 "$work/e.out" | grep error || grep error "$work/e.out")"
[ "$e_rc" = 2 ] || fail "no way to enable the drives exited $e_rc, not 2"

# ---- 5. transient: the network not up --------------------------------------------------------------------
cat > "$work/down.sh" <<DOWN
set +e
"$wc_bin" --robot "$robot" --no-realtime --duration 1 --lcm-url "$url" --command-key "$work/operator.key" > "$work/f.out" 2>&1
echo "rc=\$?" >> "$work/f.out"
DOWN
t0=$(date +%s.%N)
unshare -n bash "$work/down.sh"   # lo down all along
t1=$(date +%s.%N)
echo "  the network never up: $(grep -c '^\[.*transient' "$work/f.out") retries in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s, $(tail -n 1 "$work/f.out")"
has "rc=3" "$work/f.out" || { fail "no network: not exit 3"; cat "$work/f.out"; }
has "transient: LCM: cannot open" "$work/f.out" || fail "the retries are not said"
cat > "$work/later.sh" <<LATER
set +e
"$wc_bin" --robot "$robot" --no-realtime --duration 1 --lcm-url "$url" --command-key "$work/operator.key" > "$work/g.out" 2>&1 &
sleep 1.2
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
wait \$!; echo "rc=\$?" >> "$work/g.out"
LATER
unshare -n bash "$work/later.sh"
echo "  the network up after 1.2 s: $(grep -c 'transient' "$work/g.out") retries said, then $(tail -n 1 "$work/g.out")"
has "rc=0" "$work/g.out" || { fail "the network up during the retries: not a run"; cat "$work/g.out"; }
has "transient: LCM" "$work/g.out" || fail "the retry before the network came up is not said"

[ $rc = 0 ] && echo "restart semantics: PASS" || echo "restart semantics: FAIL"
exit $rc
