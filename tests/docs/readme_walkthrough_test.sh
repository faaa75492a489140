#!/usr/bin/env bash
# Runs the README's walkthrough ("Your own robot, the first hour") exactly as written, with the build
# directory and the output directory substituted: a README example that stops working fails here.
# Usage: readme_walkthrough_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
top=$1
build=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
block=$(awk '/<!-- walkthrough -->/{on=1; next} /<!-- \/walkthrough -->/{on=0} on && !/^```/' "$top/README.md")
[ -n "$block" ] || { echo "readme walkthrough: no block between the markers in README.md"; exit 1; }
commands=$(printf '%s\n' "$block" | grep -c '^build/' || true)
script=$(printf '%s\n' "$block" | sed -e "s|^build/|$build/|" -e "s|OUT=out/walkthrough|OUT=$tmp/out|")
cd "$top"
printf '%s\n' "$script" > "$tmp/walkthrough.sh"
bash -euo pipefail "$tmp/walkthrough.sh" > "$tmp/log" 2>&1 || {
  rc=$?
  cat "$tmp/log"
  echo "readme walkthrough: FAIL (exit $rc)"
  exit 1
}
for png in workspace plan tune; do
  [ -s "$tmp/out/$png.png" ] || { cat "$tmp/log"; echo "readme walkthrough: FAIL ($png.png not written)"; exit 1; }
done
grep -q '"completed": true' "$tmp/out/sim.json" || { cat "$tmp/out/sim.json"; echo "readme walkthrough: FAIL (the simulated move)"; exit 1; }
grep -q "recommended: STD_{T+dT}" "$tmp/log" || { cat "$tmp/log"; echo "readme walkthrough: FAIL (plan's recommendation)"; exit 1; }
echo "readme walkthrough: PASS ($commands commands as the README gives them; plots, the simulated move and the recommendation as described)"
