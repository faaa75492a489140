#!/usr/bin/env bash
# lcm-spy as a person starts it (tools/lcm/lcm-spy.sh, Java 17), on a virtual X display: it must
# load every cdpr message type from the build's jar, so that it decodes each channel by name.
# Usage: spy_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$(cd "$1" && pwd); top=$(cd "$2" && pwd)
for tool in xvfb-run java timeout; do
  command -v $tool >/dev/null || { echo "FAIL: $tool is missing (tools/scripts/setup.sh installs it)"; exit 1; }
done
types=$(ls "$top"/host/lcm/types/*.lcm | wc -l)
out=$(mktemp); trap 'rm -f "$out"' EXIT
# Spy runs until closed: wait up to 60 s for it to list its types, then end it (its process group:
# xvfb-run, Xvfb and java).
CDPR_LCM_JAR="$build/host/lcm/cdpr-lcm-types.jar" setsid xvfb-run -a "$top/tools/lcm/lcm-spy.sh" --lcm-url memq:// > "$out" 2>&1 < /dev/null &
spy=$!
for _ in $(seq 120); do
  grep -q "LCM types" "$out" && break
  kill -0 $spy 2>/dev/null || break
  sleep 0.5
done
sleep 0.5
kill -INT -- -$spy 2>/dev/null; sleep 0.5; kill -KILL -- -$spy 2>/dev/null; wait $spy 2>/dev/null
grep -q "Found $types LCM types" "$out" || {
  echo "FAIL: lcm-spy did not report $types LCM types:"; sed 's/^/  /' "$out"; exit 1; }
grep -i "exception" "$out" | grep -v "^$" && { echo "FAIL: lcm-spy threw"; exit 1; }
echo "lcm-spy: PASS (Java $(java -version 2>&1 | awk -F'"' 'NR==1{print $2}'), $types types found in the build's jar)"
