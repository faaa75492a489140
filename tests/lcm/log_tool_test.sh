#!/usr/bin/env bash
# The log converter (tools/lcm/lcm_log.py) on a simulation's own log: every published message comes
# back (summary and CSV agree with the program's count), the PLANT channel at its rate, plots
# written; a truncated log and a file that is not a log are refused with the reason.
# Usage: log_tool_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
python=/usr/bin/python3
tool() { CDPR_LCM_PYTHON="$build/host/lcm/gen/python" "$python" "$top/tools/lcm/lcm_log.py" "$@"; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
rc=0
fail() { echo "FAIL: $*"; rc=1; }
"$build/targets/host-sim/cdpr-sim" --robot "$top/targets/robots/unibo-4cable.yaml" \
  --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --max-cable-speed 2 \
  --no-lcm --log "$work/run.lcm" --json "$work/run.json" --quiet > "$work/sim.out" 2>&1 || { cat "$work/sim.out"; fail "cdpr-sim"; }
published=$("$python" -c "import json, sys; print(json.load(open(sys.argv[1]))['telemetry']['published'])" "$work/run.json")
summary=$(tool "$work/run.lcm" --summary) || fail "summary: $summary"
echo "$summary" | sed 's/^/  /'
in_log=$(echo "$summary" | awk '{ s += $3 } END { print s }')
[ "$in_log" = "$published" ] || fail "the log holds $in_log messages, the program published $published"
plant_hz=$(echo "$summary" | awk '$1 == "CDPR_SIM_PLANT" { print $(NF - 1) }')
awk -v h="${plant_hz:-0}" 'BEGIN { exit !(h > 99.5 && h < 100.5) }' || fail "PLANT at ${plant_hz:-nothing} Hz, not 100"
out=$(tool "$work/run.lcm" --csv "$work/csv") || fail "csv: $out"
rows=0
for f in "$work"/csv/*.csv; do
  channel=$(basename "$f" .csv)
  n=$(($(wc -l < "$f") - 1))
  want=$(echo "$summary" | awk -v c="$channel" '$1 == c { print $3 }')
  [ "$n" = "$want" ] || fail "$channel.csv has $n rows, the log $want messages"
  rows=$((rows + n))
done
[ "$rows" = "$published" ] || fail "the CSV files hold $rows rows, the program published $published"
header=$(head -n 1 "$work/csv/CDPR_SIM_PLANT.csv")
grep -q '^t,.*pose_5.*tensions_0' <<<"$header" || fail "PLANT.csv header: $header"
# Time strictly increasing in the PLANT CSV.
awk -F, 'NR > 2 && $1 <= last { bad = 1 } NR > 1 { last = $1 } END { exit bad }' "$work/csv/CDPR_SIM_PLANT.csv" || fail "PLANT times do not increase"
tool "$work/run.lcm" --plot "$work/run.png" > /dev/null || fail "plot"
tool --laws "$work/laws.png" "$work/run.lcm:first" "$work/run.lcm:again" > /dev/null || fail "laws plot"
for png in run laws; do
  [ "$(head -c 8 "$work/$png.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$png.png is not a PNG"
done
# Signatures (issue 41): a run with an identity; every EVENTS and PLAN message signed by it, none by
# another identity, and one altered byte makes one message not signed by it.
"$build/tools/cdpr" keygen --controller --out "$work/id" > /dev/null
"$build/tools/cdpr" keygen --controller --out "$work/other.id" > /dev/null
"$build/targets/host-sim/cdpr-sim" --robot "$top/targets/robots/unibo-4cable.yaml" \
  --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --max-cable-speed 2 \
  --no-lcm --identity "$work/id" --log "$work/signed.lcm" --quiet > "$work/sim2.out" 2>&1 || fail "cdpr-sim --identity"
sig=$(tool "$work/signed.lcm" --summary --controller "$work/id.pub") || fail "summary --controller: $sig"
echo "$sig" | grep signatures | sed 's/^/  /'
for c in EVENTS PLAN; do
  grep -Eq "CDPR_SIM_$c +signatures: [1-9][0-9]* signed by the controller, 0 unsigned, 0 not signed" <<<"$sig" ||
    fail "$c not all signed by the run's identity: $(grep "_$c " <<<"$sig")"
done
sig=$(tool "$work/signed.lcm" --summary --controller "$work/other.id.pub")
grep -Eq "CDPR_SIM_EVENTS +signatures: 0 signed by the controller, 0 unsigned, [1-9][0-9]* not signed" <<<"$sig" ||
  fail "another identity's check passed: $(grep "_EVENTS " <<<"$sig")"
"$python" - "$work/signed.lcm" "$work/altered.lcm" <<'ALTER'
import struct, sys
blob = bytearray(open(sys.argv[1], "rb").read())
at = 0
while at < len(blob):
    _, _, _, cl, dl = struct.unpack_from(">IqqII", blob, at)
    channel = bytes(blob[at + 28:at + 28 + cl])
    if channel.endswith(b"_EVENTS"):
        blob[at + 28 + cl + 20] ^= 1  # a byte of the first event's body
        break
    at += 28 + cl + dl
open(sys.argv[2], "wb").write(blob)
ALTER
sig=$(tool "$work/altered.lcm" --summary --controller "$work/id.pub")
grep -Eq "CDPR_SIM_EVENTS +signatures: [1-9][0-9]* signed by the controller, 0 unsigned, 1 not signed" <<<"$sig" ||
  fail "an altered event was not found: $(grep "_EVENTS " <<<"$sig")"
# lcm-spy's signature check (tools/lcm/spy) says the same of the same log.
jar="$build/host/lcm/cdpr-lcm-types.jar"
if [ -f "$jar" ]; then
  for log in signed altered; do
    spy=$(java -cp "/usr/share/java/lcm.jar:$jar" cdpr.spy.SignaturePlugin --controller "$work/id.pub" --log "$work/$log.lcm") ||
      fail "the spy's signature check on $log.lcm"
    mine=$(tool "$work/$log.lcm" --summary --controller "$work/id.pub" | grep signatures)
    [ "$spy" = "$mine" ] || fail "lcm-spy's and lcm_log.py's signature checks differ on $log.lcm: '$spy' / '$mine'"
  done
else
  echo "NOT CHECKED: lcm-spy's signature check (no types jar: CDPR_BUILD_JAVA off)"
fi
# Refusals: the reason, a non-zero exit, nothing written.
size=$(stat -c %s "$work/run.lcm")
head -c $((size - 10)) "$work/run.lcm" > "$work/cut.lcm"
msg=$(tool "$work/cut.lcm" --csv "$work/cut" 2>&1) && fail "a truncated log was accepted"
grep -q "truncated" <<<"$msg" || fail "truncated log: '$msg'"
msg=$(tool "$top/targets/robots/unibo-4cable.yaml" --summary 2>&1) && fail "a robot file was read as a log"
grep -q "no LCM sync word" <<<"$msg" || fail "not a log: '$msg'"
msg=$(tool --types "$work/none" "$work/run.lcm" 2>&1) && fail "missing types accepted"
grep -q "no generated Python types" <<<"$msg" || fail "missing types: '$msg'"
[ $rc = 0 ] && echo "log tool: PASS ($published messages: summary, CSV rows and the program's count agree; refusals named)"
exit $rc
