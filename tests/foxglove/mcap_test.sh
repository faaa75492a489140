#!/usr/bin/env bash
# The main job's logs as MCAP for Foxglove (tools/lcm/lcm_log.py LOG --mcap OUT --robot R):
#   - Section VI's STD_T-IS move and the forced STD_T (cables go slack) through cdpr-sim, exactly as
#     tools/scripts/run-main.sh runs them, each log turned into MCAP by lcm_log.py under Debian's
#     Python (it re-runs itself with the venv's SDK) and read back with the mcap reader against the
#     LCM log (tests/foxglove/mcap_check.py: channels, schemas, counts, every field; the scene at the
#     plant's pose, cables red exactly when slack);
#   - the committed layout (tools/foxglove/cdpr-layout.json) is what the layout builder writes for
#     the main job's robot, and every topic and field it plots is in the MCAP;
#   - the comparison picture is drawn from the MCAP (a PNG);
#   - refusals: no --robot, a robot with other cables than the log's, an existing OUT, a bad robot
#     file, a log without a scene channel: each named, non-zero, no file left behind.
# Usage: mcap_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
venv_python="$top/.venv/bin/python"
export CDPR_LCM_PYTHON="$build/host/lcm/gen/python" CDPR_CLI="$build/tools/cdpr"
tool() { /usr/bin/python3 "$top/tools/lcm/lcm_log.py" "$@"; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
rc=0
fail() { echo "FAIL: $*"; rc=1; }
"$venv_python" -c 'import foxglove, mcap, mcap_protobuf, matplotlib' || { echo "FAIL: the venv has no Foxglove SDK / mcap / matplotlib: run tools/scripts/setup.sh"; exit 1; }
robot="$top/targets/robots/unibo-4cable.yaml"
from="0.36 -0.82 -0.37 -0.35 0.51 0.12"
to="1.82 0.55 -0.37 0.38 -0.25 0"
for law in is std; do
  force=""; [ $law = std ] && force=--force
  "$build/targets/host-sim/cdpr-sim" --robot "$robot" --from $from --to $to --law $law $force --T 1.5 --alpha 0.2 \
    --max-cable-speed 2 --lcm-url memq:// --quiet --log "$work/$law.lcm" --json "$work/$law.json" > "$work/$law.out" 2>&1 \
    || { cat "$work/$law.out"; fail "cdpr-sim $law"; continue; }
  out=$(tool "$work/$law.lcm" --mcap "$work/$law.mcap" --robot "$robot" 2>&1) || { echo "$out"; fail "--mcap $law"; continue; }
  echo "  $law: $out"
  slack=""; [ $law = std ] && slack=--expect-slack
  "$venv_python" "$top/tests/foxglove/mcap_check.py" "$work/$law.mcap" "$work/$law.lcm" "$robot" \
    "$CDPR_LCM_PYTHON" "$top" $slack || fail "the $law MCAP is not its log"
done
# The layout: the committed file is the builder's output for this robot; what it plots exists.
(cd "$top/tools/foxglove" && "$venv_python" -m cdpr_foxglove.layout --robot "$robot" --out "$work/layout.json" > /dev/null) \
  || fail "layout builder"
cmp -s "$work/layout.json" "$top/tools/foxglove/cdpr-layout.json" \
  || fail "tools/foxglove/cdpr-layout.json is not what the layout builder writes (regenerate it: docs/foxglove.md)"
"$venv_python" - "$work/layout.json" "$work/is.mcap" <<'EOF' || fail "the layout plots what the MCAP does not have"
import json, re, sys
from mcap.reader import make_reader
layout = json.load(open(sys.argv[1]))
paths, topics = [], []
def walk(x):
    if isinstance(x, dict):
        if "value" in x and isinstance(x["value"], str) and x["value"].startswith("/"):
            paths.append(x["value"])
        for k, v in x.items():
            if k in ("topicToRender",) and isinstance(v, str):
                topics.append(v)
            if k == "topics" and isinstance(v, dict):
                topics.extend(v.keys())
            walk(v)
    elif isinstance(x, list):
        for v in x:
            walk(v)
walk(layout)
messages = {}
with open(sys.argv[2], "rb") as f:
    reader = make_reader(f)
    have = {c.topic for c in reader.get_summary().channels.values()}
    for schema, channel, message in reader.iter_messages(topics=["/free", "/tensions"]):
        messages.setdefault(channel.topic, []).append(json.loads(message.data))
def resolve(value, rest):
    for part in re.findall(r"[A-Za-z_][A-Za-z0-9_]*|\[\d+\]", rest):
        if part.startswith("["):
            k = int(part[1:-1])
            value = value[k] if isinstance(value, list) and k < len(value) else None
        else:
            value = value.get(part) if isinstance(value, dict) else None
    return value
bad = [t for t in topics if t not in have]
for p in paths:  # a number in most of the topic's messages (the prediction starts once the controller holds)
    topic, _, rest = p[1:].partition(".")
    msgs = messages.get("/" + topic, [])
    numbers = sum(isinstance(resolve(m, rest), (int, float)) for m in msgs)
    if numbers < 0.9 * len(msgs) or not msgs:
        bad.append(p)
if bad or not paths:
    sys.exit(f"FAIL: not in the MCAP: {bad} (plotted: {paths})")
print(f"  layout: {len(paths)} plotted fields and {len(topics)} topics, all in the MCAP")
EOF
# The comparison picture, from the MCAP.
(cd "$top/tools/foxglove" && "$venv_python" -m cdpr_foxglove.render "$work/std.mcap" --out "$work/std.png" > /dev/null) \
  || fail "render"
[ "$(head -c 8 "$work/std.png" 2> /dev/null | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "std.png is not a PNG"
# Refusals: named, non-zero, nothing written.
refused() {  # WHAT EXPECTED-TEXT OUT ARGS...
  local what=$1 text=$2 out=$3; shift 3
  local msg
  msg=$(tool "$@" 2>&1) && fail "$what was accepted"
  grep -q -- "$text" <<< "$msg" || fail "$what: '$msg' does not say '$text'"
  [ ! -e "$out" ] && [ ! -e "$out.part" ] || fail "$what left $out behind"
}
refused "--mcap without --robot" "needs --robot" "$work/a.mcap" "$work/is.lcm" --mcap "$work/a.mcap"
refused "a 3-cable robot for a 4-cable log" "4 cables, the robot file 3" "$work/b.mcap" \
  "$work/is.lcm" --mcap "$work/b.mcap" --robot "$top/targets/robots/unibo-3cable.yaml"
refused "a bad robot file" "invalid robot file" "$work/c.mcap" \
  "$work/is.lcm" --mcap "$work/c.mcap" --robot "$top/tests/data/bad_robots/01-missing-mass.yaml"
cp "$work/is.lcm" "$work/d.lcm"
head -c 100 "$work/is.mcap" > "$work/d.mcap"
msg=$(tool "$work/d.lcm" --mcap "$work/d.mcap" --robot "$robot" 2>&1) && fail "an existing OUT was written over"
grep -q "exists" <<< "$msg" || fail "existing OUT: '$msg'"
[ "$(stat -c %s "$work/d.mcap")" = 100 ] || fail "the existing OUT was changed"
tool "$work/d.lcm" --mcap "$work/d.mcap" --robot "$robot" --overwrite > /dev/null || fail "--overwrite"
/usr/bin/python3 - "$work/is.lcm" "$work/bus.lcm" <<'EOF'
import struct, sys
data = open(sys.argv[1], "rb").read()
out, at = bytearray(), 0
while at < len(data):  # keep only the BUS events: a log with no scene channel
    sync, num, utime, cl, dl = struct.unpack_from(">IqqII", data, at)
    end = at + 28 + cl + dl
    if data[at + 28:at + 28 + cl].endswith(b"BUS"):
        out += data[at:end]
    at = end
open(sys.argv[2], "wb").write(out)
EOF
refused "a log without PLANT or SETPOINT" "no PLANT or SETPOINT" "$work/e.mcap" \
  "$work/bus.lcm" --mcap "$work/e.mcap" --robot "$robot"
/usr/bin/python3 - "$work/is.lcm" "$work/short.lcm" <<'EOF'
import struct, sys
data = open(sys.argv[1], "rb").read()
out, at, plants = bytearray(), 0, 0
while at < len(data):  # the 10th PLANT event 8 bytes short, in a well-formed event: a corrupt message
    sync, num, utime, cl, dl = struct.unpack_from(">IqqII", data, at)
    channel = data[at + 28:at + 28 + cl]
    body = data[at + 28 + cl:at + 28 + cl + dl]
    if channel.endswith(b"PLANT"):
        plants += 1
        if plants == 10:
            body = body[:-8]
    out += struct.pack(">IqqII", sync, num, utime, cl, len(body)) + channel + body
    at += 28 + cl + dl
open(sys.argv[2], "wb").write(out)
EOF
refused "a log with a message that does not decode" "on CDPR_SIM_PLANT does not decode as cdpr.plant_t" "$work/f.mcap" \
  "$work/short.lcm" --mcap "$work/f.mcap" --robot "$robot"
[ $rc = 0 ] && echo "foxglove mcap: PASS (Section VI's IS and STD_T logs: every channel, schema, count and field; the scene at the plant's pose; the layout's fields; the picture; refusals named)"
exit $rc
