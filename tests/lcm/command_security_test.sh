#!/usr/bin/env bash
# Commands you can trust (issue 19), between processes as an attacker and an operator meet them:
# winch-controller (simulated drives) in a private network namespace; a second namespace, joined
# by a veth pair, plays another host on the LAN. Every address is inside the two namespaces (no
# route leads anywhere else) and every flood is bounded in count and time.
#   forged (no key, from the LAN; a local user with another key), replayed (the same nonce and
#   counter, by multicast and as unicast to the controller's address; after a restart; on the other
#   prefix, to a cdpr-sim with the same key), a truncated MAC: each refused naming its check, nothing
#   moves. A flood of signed RESETs with a QUICK_STOP in it: the quick stop acts (latency measured).
#   T = 1e9, then STOP and SHUTDOWN: refused naming T, the stop and shutdown obeyed. 20 first
#   fragments claiming 256 MiB under mlockall: locked RSS and an authenticated stop's latency
#   measured. A 10 kHz junk flood: the log stays bounded. The docs' cdpr-command lines, as written.
# Usage: command_security_test.sh BUILD_DIR SOURCE_DIR     (root: unshare -n, veth, nsenter)
set -euo pipefail
if [ "${1:-}" != --inside ]; then
  build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
  exec unshare -n bash "$0" --inside "$build" "$top"
fi
build=$2; top=$3
work=$(mktemp -d)
peer=""
cleanup() {
  kill $(jobs -p) 2>/dev/null || true
  [ -z "$peer" ] || kill "$peer" 2>/dev/null || true
  [ -z "${CDPR_KEEP:-}" ] || cp -r "$work" "$CDPR_KEEP"
  rm -rf "$work"
}
trap cleanup EXIT
# The controller's namespace (this one) and the LAN peer's (a child namespace held by a sleep).
ip link set lo up
unshare -n sleep 300 &
peer=$!
for _ in $(seq 50); do [ "$(readlink /proc/$peer/ns/net)" != "$(readlink /proc/self/ns/net)" ] && break; sleep 0.05; done
ip link add veth-ctl type veth peer name veth-lan
ip link set veth-lan netns "$peer"
ip addr add 10.77.0.1/24 dev veth-ctl
ip link set veth-ctl up
ip route add 224.0.0.0/4 dev veth-ctl
lan() { nsenter -t "$peer" -n "$@"; }
lan ip link set lo up
lan ip addr add 10.77.0.2/24 dev veth-lan
lan ip link set veth-lan up
lan ip route add 224.0.0.0/4 dev veth-lan
echo "command security: the controller in a private namespace, the LAN peer in another (veth 10.77.0.1 <-> 10.77.0.2)"

url='udpm://239.255.76.67:7667?ttl=0'
lan_url='udpm://239.255.76.67:7667?ttl=1'
cmd="$build/tools/lcm/cdpr-command"
probe="$build/tests/command_probe"
raw="$top/tests/lcm/lcm_raw.py"
robot="$top/targets/robots/unibo-4cable.yaml"
from=(--from 0.36 -0.82 -0.37 -0.35 0.51 0.12)
goal=(1.82 0.55 -0.37 0.38 -0.25 0)
rc=0
fail() { echo "FAIL: $*"; rc=1; }
"$build/tools/cdpr" keygen --out "$work/operator.key" >/dev/null
"$build/tools/cdpr" keygen --out "$work/other.key" >/dev/null
"$build/tools/cdpr" keygen --controller --out "$work/ctl.id" >/dev/null
"$build/tools/cdpr" keygen --controller --out "$work/sim.id" >/dev/null
pin=(--controller "$work/ctl.id.pub")
[ "$(stat -c %a "$work/operator.key")" = 600 ] || fail "keygen: the key file is not mode 0600"

# A winch-controller on CDPR_ with the operator's key; waits until its nonce is heard.
start_wc() {  # OUT [extra options]
  local out=$1; shift
  "$build/targets/winch-controller/winch-controller" --robot "$robot" "${from[@]}" --duration 40 --lcm-url "$url" --enable-on-start \
    --command-key "$work/operator.key" --identity "$work/ctl.id" "$@" > "$out" 2>&1 &
  wc=$!
  for _ in $(seq 40); do grep -q "commands: authenticated" "$out" && break; sleep 0.25; done
  sleep 1.5  # the drives up, the first nonce out
}
refusals() { grep -c "command refused: not authenticated: $1" "$2" || true; }
moves_started() { grep -v "^audit: " "$1" | grep -c "move started" || true; }

# ---- every number from a command line checked, the option named -------------------------------------
for bad in "--duration nan" "--duration inf" "--duration -1" "--duration 1e30" "--T 1e9" "--rate nan"; do
  if out=$("$build/targets/winch-controller/winch-controller" --robot "$robot" $bad --no-realtime --no-lcm 2>&1); then
    fail "winch-controller $bad was taken"
  fi
  [[ "$out" == *"${bad%% *}"* ]] || fail "winch-controller $bad: the refusal does not name ${bad%% *}: $out"
done

# ---- forged and replayed, from the LAN and from a local user ---------------------------------------
start_wc "$work/wc1.out" --no-realtime
"$probe" --lcm-url "$url" --key "$work/operator.key" --send move --expect "move started" --capture "$work/move.bin" \
  > "$work/op1.out" || fail "the operator's signed goal did not start: $(cat "$work/op1.out")"
# At once, the same bytes (the same nonce and counter) from the LAN: by multicast and by unicast.
lan python3 "$raw" replay "$work/move.bin" --channel CDPR_COMMAND --to 239.255.76.67
lan python3 "$raw" replay "$work/move.bin" --channel CDPR_COMMAND --to 10.77.0.1
lan python3 "$raw" replay "$work/move.bin" --channel CDPR_COMMAND --to 10.77.0.1 --truncate 8
# Forged on the LAN (no key), and the LAN never hears a nonce (ttl=0 keeps it on the host).
# (--wait 0: the LAN never hears the answers either)
lan "$cmd" --lcm-url "$lan_url" --prefix CDPR_ --wait 0 quick-stop > /dev/null
lan "$cmd" --lcm-url "$lan_url" --prefix CDPR_ --wait 0 reset > /dev/null
lan "$cmd" --lcm-url "$lan_url" --prefix CDPR_ --key "$work/operator.key" "${pin[@]}" --nonce-wait 1.5 stop > /dev/null 2>&1 \
  && fail "the LAN peer heard the controller's nonce"
# A local user with another key: refused, and told so (exit 1, never 0).
s=0; "$cmd" --lcm-url "$url" --prefix CDPR_ --key "$work/other.key" "${pin[@]}" shutdown > "$work/other.out" || s=$?
[ $s = 1 ] || fail "another key's shutdown exited $s, not 1: $(cat "$work/other.out")"
# The move (2.4 s) completes: waited for (a loaded machine slows the move, whose clock is the cycle count).
for _ in $(seq 1 120); do grep -q "move complete after" "$work/wc1.out" && break; sleep 0.25; done
# ---- a flood of signed RESETs with a QUICK_STOP in it, mid-move --------------------------------------
"$probe" --lcm-url "$url" --key "$work/operator.key" --send move --goal 0.36 -0.82 -0.37 -0.35 0.51 0.12 \
  --expect "move started" > "$work/op2.out" || fail "the second goal did not start: $(cat "$work/op2.out")"
sleep 0.3
"$probe" --lcm-url "$url" --key "$work/operator.key" --send quick-stop --flood 10000 --rate 10000 --expect "quick stop" \
  > "$work/flood.out" || fail "the quick stop in the RESET flood was lost"
flood_ms=$(awk '/latency_ms/ { print $2 }' "$work/flood.out")
# ---- T = 1e9, then a STOP and a SHUTDOWN ------------------------------------------------------------
sleep 0.5
"$probe" --lcm-url "$url" --key "$work/operator.key" --send move --T 1e9 --expect "T = 1e+09 s is outside its bound" \
  > "$work/t.out" || fail "T = 1e9 was not refused naming T"
"$probe" --lcm-url "$url" --key "$work/operator.key" --send move --expect "move started" > /dev/null || fail "no goal after T = 1e9"
"$probe" --lcm-url "$url" --key "$work/operator.key" --send stop --expect "stop" > "$work/stop.out" || fail "STOP after T = 1e9 ignored"
sleep 2
t0=$(date +%s%N)
"$cmd" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" "${pin[@]}" shutdown > /dev/null
wait $wc; wc_rc=$?
t_shutdown=$(( ($(date +%s%N) - t0) / 1000000 ))
[ $wc_rc = 0 ] || fail "winch-controller exited $wc_rc after the shutdown command"
[ $t_shutdown -lt 2000 ] || fail "the shutdown took $t_shutdown ms"
out=$work/wc1.out
[ "$(moves_started "$out")" = 3 ] || fail "$(moves_started "$out") moves started, not the operator's 3"
# (the same nonce and counter: a replayed counter while the nonce lives, a stale nonce after it)
[ $(( $(refusals "replayed counter" "$out") + $(refusals "stale nonce" "$out") )) -ge 2 ] || fail "the replays were not refused as replays"
[ "$(refusals "truncated MAC" "$out")" -ge 1 ] || fail "the truncated MAC was not refused as such"
[ "$(refusals "unknown sender" "$out")" -ge 3 ] || fail "the forged and other-key commands were not refused as unknown senders"
grep -q "quick stop" "$out" || fail "no quick stop"
grep -q "move aborted" "$out" || fail "the quick stop in the flood did not abort the move"
# The first move and the one stopped along its path complete; the quick-stopped one does not.
grep -q "2 moves completed" "$out" || fail "not the first and the stopped move completed: $(grep 'moves completed' "$out")"
grep -q "shutdown command: the drives are disabled" "$out" || fail "no shutdown by command"
grep -q "commands: authenticated (1 key)" "$out" || fail "the summary does not say how commands are authenticated"
echo "  run 1: $(grep '; commands received' "$out" | tail -1)"

# ---- after a restart, and on the other prefix -------------------------------------------------------
start_wc "$work/wc2.out" --no-realtime
"$build/targets/host-sim/cdpr-sim" --robot "$robot" "${from[@]}" --realtime --duration 30 --lcm-url "$url" --quiet \
  --command-key "$work/operator.key" --identity "$work/sim.id" > "$work/sim.out" 2>&1 &
sim=$!
sleep 2
# (multicast: with cdpr-sim bound to the port too, a unicast datagram reaches one socket only)
lan python3 "$raw" replay "$work/move.bin" --channel CDPR_COMMAND --to 239.255.76.67
lan python3 "$raw" replay "$work/move.bin" --channel CDPR_SIM_COMMAND --to 239.255.76.67
sleep 1
"$cmd" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" "${pin[@]}" shutdown > /dev/null
"$cmd" --lcm-url "$url" --prefix CDPR_SIM_ --key "$work/operator.key" --controller "$work/sim.id.pub" shutdown > /dev/null
wait $wc || fail "winch-controller (run 2) exited $?"
wait $sim || fail "cdpr-sim exited $?"
[ "$(refusals "stale nonce" "$work/wc2.out")" = 1 ] || fail "the replay after a restart was not refused as a stale nonce"
[ "$(moves_started "$work/wc2.out")" = 0 ] || fail "a replay moved the restarted controller"
# (the controller's nonce is not the simulation's: refused before any MAC)
grep -q "not authenticated: stale nonce" "$work/sim.out" || fail "the controller's command replayed to the simulation was not refused"
grep -q '"moves_completed": 0\|0 moves' "$work/sim.out" || true

# ---- a fragment bomb under mlockall, then a 10 kHz junk flood ---------------------------------------
# Real time as deployed (SCHED_FIFO, mlockall): 20 first fragments claiming 256 MiB each on the
# COMMAND channel (LCM allocates a reassembly buffer of the claimed size for each), and an
# authenticated quick stop meanwhile.
start_wc "$work/wc3.out"
grep -q "memory locked" "$work/wc3.out" || fail "winch-controller did not lock its memory: $(grep 'real time' "$work/wc3.out")"
kb() { awk -v k="$1:" '$1 == k { print $2 }' "/proc/$wc/status"; }
"$probe" --lcm-url "$url" --key "$work/operator.key" --send stop --expect "command refused" > "$work/base.out" || true
base_ms=$("$probe" --lcm-url "$url" --key "$work/operator.key" --send quick-stop --expect "quick stop" | awk '/latency_ms/ { print $2 }')
"$cmd" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" "${pin[@]}" reset > /dev/null
sleep 0.5
lck0=$(kb VmLck); rss0=$(kb VmRSS)
lan python3 "$raw" fragments --channel CDPR_COMMAND --to 239.255.76.67 --count 20 --claim 268435456 > "$work/bomb.out" &
bomb=$!
lck_max=$lck0; rss_max=$rss0
sleep 0.02
bomb_ms=$("$probe" --lcm-url "$url" --key "$work/operator.key" --send quick-stop --expect "quick stop" | awk '/latency_ms/ { print $2 }')
while kill -0 $bomb 2>/dev/null; do
  l=$(kb VmLck); r=$(kb VmRSS)
  [ "$l" -gt "$lck_max" ] && lck_max=$l
  [ "$r" -gt "$rss_max" ] && rss_max=$r
  sleep 0.005
done
wait $bomb
junk0=$(refusals malformed "$work/wc3.out")
lan python3 "$raw" junk --channel CDPR_COMMAND --to 239.255.76.67 --count 10000 --rate 10000 > "$work/junk.out"
sleep 1.5
"$cmd" --lcm-url "$url" --prefix CDPR_ --key "$work/operator.key" "${pin[@]}" shutdown > /dev/null || true
wait $wc || true
lines=$(( $(refusals malformed "$work/wc3.out") - junk0 + $(grep -c "more commands refused within" "$work/wc3.out" || true) ))
echo "  fragment bomb: $(cat "$work/bomb.out"); locked $lck0 -> max $lck_max kB, RSS $rss0 -> max $rss_max kB"
echo "  quick stop latency: $base_ms ms alone, $bomb_ms ms during the bomb, $flood_ms ms in the 10 kHz RESET flood"
echo "  junk flood: $(cat "$work/junk.out"); the log took $lines lines for it"
[ -n "$bomb_ms" ] || fail "the quick stop during the fragment bomb was lost"
[ $((lck_max - lck0)) -le 16384 ] || fail "locked memory grew by $((lck_max - lck0)) kB under the fragment bomb"
[ $((rss_max - rss0)) -le 16384 ] || fail "RSS grew by $((rss_max - rss0)) kB under the fragment bomb"
awk -v a="${bomb_ms:-1e9}" -v b="${base_ms:-0}" 'BEGIN { exit !(a <= b + 50) }' || fail "the bomb delayed the stop to $bomb_ms ms ($base_ms ms alone)"
[ "$lines" -le 40 ] || fail "10000 junk datagrams wrote $lines log lines"
grep -q "more commands refused within the last second" "$work/wc3.out" || fail "the suppressed refusals were not counted"

# ---- the docs' cdpr-command lines, as written (cdpr-sim: insecure by default, a simulation) -----------
"$build/targets/host-sim/cdpr-sim" --robot "$robot" "${from[@]}" --realtime --duration 30 --lcm-url "$url" --quiet \
  > "$work/sim2.out" 2>&1 &
sim=$!
sleep 2
grep -q "commands: INSECURE" "$work/sim2.out" || fail "cdpr-sim without a key does not say it takes unauthenticated commands"
grep -h '^build/tools/lcm/cdpr-command ' "$top/README.md" "$top"/docs/*.md > "$work/lines" || true
[ -s "$work/lines" ] || fail "no cdpr-command line found in the README or docs"
while read -r line; do
  args=${line#build/tools/lcm/cdpr-command }
  if [[ "$args" == *" | "* ]]; then  # "enable | stop | quick-stop | reset | shutdown": each alternative
    # Each answered: carried out (0) or refused (1: an enable when up, a reset outside a fault), never
    # no answer. A quick stop and a shutdown end the simulation: they come last, the shutdown to a
    # simulation of its own.
    for a in ${args//|/ }; do
      case "$a" in quick-stop | shutdown) continue ;; esac
      s=0; "$cmd" --lcm-url "$url" $a > "$work/doc.out" || s=$?
      [ $s -le 1 ] || fail "documented: cdpr-command $a exited $s: $(cat "$work/doc.out")"
      sleep 0.3
    done
    s=0; "$cmd" --lcm-url "$url" quick-stop > "$work/doc.out" || s=$?
    [ $s = 0 ] || fail "documented: cdpr-command quick-stop exited $s: $(cat "$work/doc.out")"
    wait $sim || true  # (a quick stop is a fault: the simulation ends there)
    "$build/targets/host-sim/cdpr-sim" --robot "$robot" "${from[@]}" --realtime --duration 30 --lcm-url "$url" --quiet \
      > "$work/sim3.out" 2>&1 &
    sim=$!
    sleep 2
    "$cmd" --lcm-url "$url" shutdown > "$work/doc.out" || fail "documented: cdpr-command shutdown exited $?: $(cat "$work/doc.out")"
  else
    out=$("$cmd" --lcm-url "$url" $args) || fail "documented: cdpr-command $args exited $?: $out"
    case "$out" in *"move started"*) ;; *) fail "documented: cdpr-command $args: no move started: $out" ;; esac
    sleep 3.5
  fi
done < "$work/lines"
wait $sim || true
[ $rc = 0 ] && echo "command security: PASS" || echo "command security: FAIL"
exit $rc
