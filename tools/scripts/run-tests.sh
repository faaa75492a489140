#!/usr/bin/env bash
# Builds and runs every test: unit, integration, vcan (a real kernel vcan0: natively, or in a VM),
# fuzz (bounded libFuzzer run), the bare-metal cross-build check and the benchmark smoke runs.
# The integration tests read the authors' experiments from ../shared/data when present.
# Usage: tools/scripts/run-tests.sh [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
cd "$build"
rc=0
ctest --output-on-failure -j"$(nproc)" --timeout 900 || rc=$?
# What ctest hides for passing tests but a reader needs: where the CAN tests ran, the capture
# check, the bare-metal sizes, the fuzzing statistics, the comparisons with the paper.
log=Testing/Temporary/LastTest.log
if [ -f "$log" ]; then
  echo
  echo "== highlights =="
  grep -hE "^vcan runner:|vcan tests: real kernel|capture check:|SocketCAN throughput|baremetal check:|^ +text|cdpr_baremetal.elf|fuzz: PASS|stat::number_of_executed_units|experiments compared|distance to the measured|^  [234] cables, mode|printed eps|eps3 held|band shaper \[|law [0-9]: duration|mode [0-9]: modal|bus load, 4 drives|master heartbeat lost|master silent|random moves|whole simulated cycle|sim over vcan0|lcm processes:|foxglove (geometry|mcap|live):|  viewer 1 |  winch-controller: [0-9]+ scene|lcm-spy:|log tool:|axial modes [0-9]|counts/rev, EA|STD_T\+dT, cable 4|readme walkthrough:|^compared: [0-9]|^qemu run:|^chip figures:|: CRB [0-9]|equilibria \(|close pair: case|no noise: worst|^ +[0-9] [|] +[0-9]+ |^packaging: |^example 0[1-5]|^deb: |^options: |^install tree|^find_package.cdpr|^service pre-check|format check:|pipefail check:|function length:|include rules:|doc links:|identification Jacobian|real data, all|plant \+ pencil \+ ident" "$log" | sed 's/^/  /' || true
fi
exit $rc
