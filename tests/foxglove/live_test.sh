#!/usr/bin/env bash
# The live bridge (tools/foxglove/cdpr-foxglove) against cdpr-sim and winch-controller, in a private
# network namespace (LCM multicast and the WebSocket stay on its loopback), with WebSocket clients
# that speak Foxglove's protocol (tests/foxglove/ws_client.py, no browser):
#   - Section VI's path (IS law, T = 3 s) on cdpr-sim in real time, once with no bridge and once with the bridge
#     running, a viewer subscribed, the bridge killed (SIGKILL) mid-move and started again, a second
#     viewer and a slow one (subscribed, reading nothing for 2.5 s): the simulation's summary (every
#     move's residuals and tensions, slack events, messages published, none dropped) is the same;
#   - the viewers receive foxglove.SceneUpdate at the stated rate (--rate 30: within 20 %), the raw
#     PLANT channel at the telemetry's 100 Hz, the scene with every cable, the platform and its
#     prediction; the slow viewer loses messages, the others do not slow down;
#   - winch-controller (prefix CDPR_, no plant): the scene at the generator's pose, cables coloured
#     by the model's tensions (MODAL), not grey;
#   - a short PLANT message, junk, another robot's PLANT and a NaN pose are counted and the bridge
#     goes on;
#   - refusals: a bad robot file exits 2 with the loader's reason; a port in use exits 3.
# Usage: live_test.sh BUILD_DIR SOURCE_DIR     (root: unshare -n)
set -euo pipefail
if [ "${1:-}" != --inside ]; then
  build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
  exec unshare -n bash "$0" --inside "$build" "$top" < /dev/null
fi
build=$2; top=$3
work=$(mktemp -d)
cleanup() { kill $(jobs -p) 2> /dev/null || true; [ -z "${CDPR_KEEP:-}" ] || cp -r "$work" "$CDPR_KEEP"; rm -rf "$work"; }
trap cleanup EXIT
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo 2> /dev/null || true
# TCP send buffers of at most 64 KiB in this namespace: a viewer that reads nothing then backs up into
# the bridge's own per-viewer queue within a second (which drops), not into megabytes of the kernel's.
sysctl -q -w net.ipv4.tcp_wmem="4096 16384 65536"
export CDPR_LCM_PYTHON="$build/host/lcm/gen/python" CDPR_CLI="$build/tools/cdpr"
py="$top/.venv/bin/python"
"$py" -c 'import foxglove, lcm, websockets' || { echo "FAIL: the venv has no Foxglove SDK / lcm / websockets: run tools/scripts/setup.sh"; exit 1; }
url='udpm://239.255.76.67:7667?ttl=0'
robot="$top/targets/robots/unibo-4cable.yaml"
rate=30
rc=0
fail() { echo "FAIL: $*"; rc=1; }
sim=("$build/targets/host-sim/cdpr-sim" --robot "$robot" --from 0.36 -0.82 -0.37 -0.35 0.51 0.12
  --to 1.82 0.55 -0.37 0.38 -0.25 0 --law is --T 3 --alpha 0.2 --max-cable-speed 2 --realtime --duration 8
  --lcm-url "$url" --quiet)
bridge() {  # OUT [options]: starts the bridge, waits for its address line; pid in $bridge_pid
  local out=$1; shift
  "$top/tools/foxglove/cdpr-foxglove" --robot "$robot" --lcm-url "$url" --port 8765 --rate $rate "$@" > "$out" 2>&1 &
  bridge_pid=$!
  for _ in $(seq 100); do grep -q "ws://" "$out" && return 0; sleep 0.1; done
  cat "$out"; fail "the bridge did not start"; return 1
}
client() {  # OUT ARGS...
  local out=$1; shift
  "$py" "$top/tests/foxglove/ws_client.py" ws://127.0.0.1:8765 --out "$out" "$@" &
}
field() { "$py" -c "import json, sys; j = json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

# ---- 1. the simulation alone, then with the bridge killed and restarted mid-move -------------------
"${sim[@]}" --json "$work/alone.json" > "$work/alone.out" 2>&1 || { cat "$work/alone.out"; fail "cdpr-sim alone"; }
bridge "$work/b1.out"
b1=$bridge_pid
client "$work/c1.json" --topics /scene /tf /events --seconds 2.5
c1=$!
sleep 1
"${sim[@]}" --json "$work/watched.json" > "$work/watched.out" 2>&1 &
simpid=$!
sleep 1.2   # mid-move: the move (T = 3 s) runs from 0.04 s to about 3.9 s
kill -9 $b1; wait $b1 2> /dev/null || true
killed_at=$(date +%s.%N)
bridge "$work/b2.out"
restart_s=$(awk -v a="$killed_at" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
b2=$bridge_pid
client "$work/c2.json" --topics /scene CDPR_SIM_PLANT /events --seconds 3
c2=$!
client "$work/slow.json" --topics /scene /tf CDPR_SIM_PLANT CDPR_SIM_SETPOINT CDPR_SIM_DRIVES --stall 2.5 --seconds 1
slow=$!
wait $c1 || fail "viewer 1 (its bridge killed under it) did not end cleanly"
wait $c2 || fail "viewer 2"
wait $slow || fail "the slow viewer"
wait $simpid || { cat "$work/watched.out"; fail "cdpr-sim watched"; }
# What the LAN may send: a PLANT message 8 bytes short (its fingerprint right), junk, one of a
# 3-cable robot and one whose pose is NaN; the bridge counts them and goes on.
CDPR_TYPES="$CDPR_LCM_PYTHON" "$py" -c 'import os, sys; sys.path.insert(0, os.environ["CDPR_TYPES"])
from cdpr import plant_t
m = plant_t(); m.n = 4; open(sys.argv[1], "wb").write(m.encode())
m.n = 3; open(sys.argv[2], "wb").write(m.encode())
m.n = 4; m.pose = [float("nan")] * 6; open(sys.argv[3], "wb").write(m.encode())' "$work/plant.bin" "$work/plant3.bin" "$work/nan.bin"
"$py" "$top/tests/lcm/lcm_raw.py" replay "$work/plant.bin" --channel CDPR_SIM_PLANT --to 239.255.76.67 --truncate 8
"$py" "$top/tests/lcm/lcm_raw.py" replay "$work/plant3.bin" --channel CDPR_SIM_PLANT --to 239.255.76.67
"$py" "$top/tests/lcm/lcm_raw.py" replay "$work/nan.bin" --channel CDPR_SIM_PLANT --to 239.255.76.67
"$py" "$top/tests/lcm/lcm_raw.py" junk --channel CDPR_SIM_PLANT --to 239.255.76.67 --count 5 --rate 100 > /dev/null
sleep 0.5
kill -INT $b2; wait $b2 || fail "the bridge did not exit 0 on SIGINT"
grep -q "5 of unknown types, 1 undecodable, 2 not drawable" "$work/b2.out" || fail "junk and bad PLANTs: $(tail -n 1 "$work/b2.out")"
grep -q "warning: PLANT has 3 cables, the robot file 4" "$work/b2.out" || fail "the 3-cable PLANT was not said: $(cat "$work/b2.out")"
echo "  bridge killed 1.2 s into the move, serving again $restart_s s later; $(tail -n 1 "$work/b2.out")"
same=$("$py" - "$work/alone.json" "$work/watched.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for j in (a, b):
    for k in ("wall_s", "speed"):
        j.pop(k)
    j["telemetry"].pop("waits")
print("same" if a == b else f"differ: {a} {b}")
EOF
)
[ "$same" = same ] || fail "the summary with the bridge killed and restarted is not the one without: $same"
[ "$(field "$work/watched.json" 'j["telemetry"]["dropped"]')" = 0 ] || fail "the simulation dropped telemetry"
# Rates: the scene at --rate, PLANT at the telemetry's 100 Hz; what the scene holds.
"$py" - "$work/c1.json" "$work/c2.json" "$work/slow.json" "$rate" <<'EOF' || rc=1
import json, sys
c1, c2, slow = (json.load(open(p)) for p in sys.argv[1:4])
rate = float(sys.argv[4])
bad = []
def hz(c, topic):
    t = c["times"].get(topic, [])
    return (len(t) - 1) / (t[-1] - t[0]) if len(t) > 2 and t[-1] > t[0] else 0.0
for name, c in (("viewer 1", c1), ("viewer 2", c2)):
    if c["advertised"].get("/scene") != ["foxglove.SceneUpdate", "protobuf"]:
        bad.append(f"{name}: /scene advertised as {c['advertised'].get('/scene')}")
    r = hz(c, "/scene")
    if abs(r - rate) > 0.2 * rate:
        bad.append(f"{name}: /scene at {r:.1f} Hz, not {rate:g}")
    ids = set(c["last_scene"])
    want = {"frame", "platform", "platform_predicted"} | {f"cable/{k}" for k in "1234"} | {f"pulley/{k}" for k in "1234"}
    if not want <= ids:
        bad.append(f"{name}: the scene lacks {sorted(want - ids)}")
if c1["advertised"].get("/tf") != ["foxglove.FrameTransforms", "protobuf"]:
    bad.append(f"/tf advertised as {c1['advertised'].get('/tf')}")
# Mid-move: the first bridge saw the move start, not end; the second saw it end.
if "move started" not in c1["logs"] or "move complete" in c1["logs"] or "move complete" not in c2["logs"]:
    bad.append(f"not killed mid-move: events before the kill {c1['logs']}, after {c2['logs']}")
if "goal" not in c1["last_scene"]:
    bad.append("viewer 1 (from the start) never saw the goal")
p = hz(c2, "CDPR_SIM_PLANT")
if abs(p - 100) > 20:
    bad.append(f"PLANT at {p:.1f} Hz, not 100")
if c2["advertised"].get("CDPR_SIM_PLANT") != ["cdpr.plant_t", "json"]:
    bad.append(f"PLANT advertised as {c2['advertised'].get('CDPR_SIM_PLANT')}")
first = c2["first"].get("CDPR_SIM_PLANT", {})
if len(first.get("pose", [])) != 6 or len(first.get("tensions", [])) != 5:
    bad.append(f"PLANT's JSON: {first}")
# The slow viewer: its five topics at 30 + 30 + 100 + 100 + 100 messages/s over its 2.5 s stall and
# 1 s of reading; it gets its queue's and the buffers' worth and the newest, the rest is dropped.
got = sum(slow["counts"].values())
published = 3.5 * (2 * rate + 300)
print(f"  viewer 1 /scene {hz(c1, '/scene'):.1f} Hz, viewer 2 /scene {hz(c2, '/scene'):.1f} Hz and PLANT {p:.1f} Hz; "
      f"the slow viewer received {got} messages in 1 s after a 2.5 s stall (about {published:.0f} were published for it)")
if got >= 0.8 * published:
    bad.append("the slow viewer lost nothing: the server queued it all")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
EOF

# ---- 2. winch-controller: no plant, the generator's pose, the model's tensions ----------------------
bridge "$work/b3.out" --prefix CDPR_
b3=$bridge_pid
client "$work/c3.json" --topics /scene CDPR_SETPOINT --seconds 2
c3=$!
"$build/targets/winch-controller/winch-controller" --robot "$robot" --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 \
  --to 1.82 0.55 -0.37 0.38 -0.25 0 --rate 500 --duration 4 --no-realtime --enable-on-start --lcm-url "$url" \
  --quiet > "$work/wc.out" 2>&1 || { cat "$work/wc.out"; fail "winch-controller"; }
wait $c3 || fail "the winch-controller viewer"
kill -TERM $b3; wait $b3 || fail "the bridge did not exit 0 on SIGTERM"
"$py" - "$work/c3.json" <<'EOF' || rc=1
import json, sys
c = json.load(open(sys.argv[1]))
s = c["last_scene"]
bad = []
if "platform" not in s or "platform_predicted" in s:
    bad.append(f"winch-controller's scene: {sorted(s)} (one platform, at the generator's pose)")
grey = [k for k, v in s.items() if k.startswith("cable/") and v[:3] == [0.6, 0.6, 0.6]]
if grey or not any(k.startswith("cable/") for k in s):
    bad.append(f"cables without a tension: {grey or 'none drawn'}")
if c["counts"].get("/scene", 0) < 20:
    bad.append(f"{c['counts'].get('/scene', 0)} scene updates from winch-controller in 2 s")
print(f"  winch-controller: {c['counts'].get('/scene', 0)} scene updates in 2 s, cables coloured by the model's tensions")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
EOF

# ---- 3. refusals ------------------------------------------------------------------------------------
bad_robot="$top/tests/data/bad_robots/01-missing-mass.yaml"
set +e
msg=$("$top/tools/foxglove/cdpr-foxglove" --robot "$bad_robot" --duration 1 2>&1); code=$?
set -e
[ $code = 2 ] && grep -q "invalid robot file" <<< "$msg" || fail "a bad robot file: exit $code, '$msg'"
"$py" -c 'import socket, time
s = socket.socket()
s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # past the TIME_WAIT of the viewers above
s.bind(("127.0.0.1", 8765)); s.listen(); time.sleep(20)' &
holder=$!
sleep 0.5
set +e
msg=$("$top/tools/foxglove/cdpr-foxglove" --robot "$robot" --port 8765 --duration 1 2>&1); code=$?
set -e
kill $holder
[ $code = 3 ] && grep -q "cannot serve" <<< "$msg" || fail "a port in use: exit $code, '$msg'"
[ $rc = 0 ] && echo "foxglove live: PASS (cdpr-sim's summary unchanged by a bridge killed and restarted mid-move; scene at $rate Hz to every viewer, a slow one losing its own messages; winch-controller drawn from its setpoints; refusals exit 2 and 3)"
exit $rc
