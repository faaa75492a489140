#!/usr/bin/env bash
# Builds the CANopen decoder fuzz target with clang's libFuzzer (+ASan/UBSan) and runs it for a
# bounded time. Usage: run-fuzz.sh SOURCE_DIR BUILD_DIR [SECONDS]
set -euo pipefail
src=$1; out=$2; seconds=${3:-60}
command -v clang++ >/dev/null || { echo "FAIL: clang++ missing (apt-get install clang libfuzzer-14-dev libclang-rt-14-dev)"; exit 1; }
mkdir -p "$out/corpus"
clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$src/lib/include" -I/usr/include/eigen3 \
  "$src/tests/fuzz/bus_decoders_fuzz.cpp" "$src/lib/src/canopen.cpp" "$src/lib/src/cia402.cpp" \
  "$src/lib/src/drive_master.cpp" "$src/lib/src/winch_map.cpp" "$src/lib/src/status.cpp" -o "$out/bus_decoders_fuzz"
# The committed seeds include every input that once found a bug (regressions run first).
cp -n "$src"/tests/fuzz/corpus/* "$out/corpus/" 2>/dev/null || true
set +e
# A fixed seed and run count make the CI run reproducible (the time bound only caps a slow machine);
# exploratory fuzzing: run the binary by hand without -seed/-runs.
"$out/bus_decoders_fuzz" -seed=20261213 -runs=${CDPR_FUZZ_RUNS:-5000000} -max_total_time="$seconds" -max_len=256 \
  -print_final_stats=1 -artifact_prefix="$out/" \
  "$out/corpus" > "$out/fuzz.log" 2>&1
rc=$?
set -e
grep -E "runtime error|ERROR|SUMMARY|artifact|stat::" "$out/fuzz.log" | tail -n 12
if [ $rc -ne 0 ]; then
  echo "fuzz: FAIL (exit $rc; the crashing input is in $out/, add it to tests/fuzz/corpus/ once fixed)"
  exit $rc
fi
echo "fuzz: PASS (${seconds} s of libFuzzer on the CANopen decoders and DriveMaster, no crash)"
