#!/usr/bin/env bash
# Builds one libFuzzer target with clang (+ASan/UBSan) and runs it for a bounded, reproducible time.
#   run-fuzz.sh SOURCE_DIR OUT_DIR SECONDS [TARGET] [BUILD_DIR]
# TARGET: bus_decoders (default: the CANopen decoders and DriveMaster), robot_file (the robot-file
# loader, seeded with every bad robot file and the shipped ones), lcm_command (the LCM COMMAND
# verifier and decoder; BUILD_DIR gives the generated LCM headers and the libraries it links).
set -euo pipefail
src=$1; out=$2; seconds=${3:-60}; target=${4:-bus_decoders}; build=${5:-}
command -v clang++ >/dev/null || { echo "FAIL: clang++ missing (apt-get install clang libfuzzer-14-dev libclang-rt-14-dev)"; exit 1; }
mkdir -p "$out/corpus"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$src/lib/include" -I"$src/host/include" -I/usr/include/eigen3)
lib="$src/lib/src"
case "$target" in
  bus_decoders)
    clang++ "${flags[@]}" "$src/tests/fuzz/bus_decoders_fuzz.cpp" "$lib/bus/canopen.cpp" "$lib/bus/cia402.cpp" \
      "$lib/bus/drive_master.cpp" "$lib/bus/master_context.cpp" "$lib/bus/master_config.cpp" \
      "$lib/bus/sdo_configurator.cpp" "$lib/bus/heartbeat.cpp" "$lib/bus/cia402_drive.cpp" "$lib/bus/winch_map.cpp" "$lib/winch/winch_params.cpp" \
      "$lib/status.cpp" -o "$out/fuzzer"
    # The committed seeds include every input that once found a bug (regressions run first).
    cp -n "$src"/tests/fuzz/corpus/* "$out/corpus/" 2>/dev/null || true
    max_len=256; what="the CANopen decoders and DriveMaster" ;;
  robot_file)
    clang++ "${flags[@]}" "$src/tests/fuzz/robot_file_fuzz.cpp" "$src/host/config/robot_file.cpp" \
      "$src/host/config/authors_robot.cpp" "$src/host/config/yaml_keys.cpp" "$src/host/io/atomic_file.cpp" \
      "$lib/model/robot_validation.cpp" "$lib/bus/winch_map.cpp" "$lib/winch/winch_params.cpp" "$lib/status.cpp" -lyaml-cpp -o "$out/fuzzer"
    for f in "$src"/tests/fuzz/corpus-robot-file/* "$src"/tests/data/bad_robots/*.yaml "$src"/targets/robots/*.yaml \
             "$src"/tests/data/user_robots/*.yaml; do
      cp -n "$f" "$out/corpus/$(basename "$f")"
    done
    max_len=8192; what="the robot-file loader"
    runs=${CDPR_FUZZ_RUNS:-40000} ;;  # a fixed count the time cap never cuts: the same inputs every run
  lcm_command)
    [ -n "$build" ] || { echo "FAIL: lcm_command needs BUILD_DIR"; exit 1; }
    inc=(-I"$build/host/lcm/gen/cpp")
    clang++ -std=c++17 -O1 "${inc[@]}" -I"$src/lib/include" -I"$src/host/include" -I/usr/include/eigen3 \
      -DCDPR_WRITE_SEEDS "$src/tests/fuzz/lcm_command_fuzz.cpp" -o "$out/write-seeds" \
      "$build/host/lcm/libcdpr_host_lcm.a" "$build/host/libcdpr_host_io.a" "$build/host/libcdpr_host_auth.a" "$build/host/libcdpr_host_sim.a" "$build/host/libcdpr_host_can.a" "$build/host/libcdpr_host_control.a" \
      "$build/host/libcdpr_host_io.a" "$build/lib/libcdpr_core.a" -llcm -lsodium -lyaml-cpp -lpthread
    "$out/write-seeds" "$out/corpus"
    cp -n "$src"/tests/fuzz/corpus-lcm-command/* "$out/corpus/" 2>/dev/null || true  # found bugs first
    clang++ "${flags[@]}" "${inc[@]}" "$src/tests/fuzz/lcm_command_fuzz.cpp" "$src/host/lcm/command_decode.cpp" \
      "$src/host/auth/command_auth.cpp" "$src/host/auth/identity.cpp" "$src/host/auth/operators.cpp" \
      "$build/host/lcm/libcdpr_host_lcm.a" "$build/host/libcdpr_host_io.a" "$build/host/libcdpr_host_sim.a" "$build/host/libcdpr_host_can.a" "$build/host/libcdpr_host_control.a" \
      "$build/lib/libcdpr_core.a" -llcm -lsodium -lyaml-cpp -lpthread \
      -o "$out/fuzzer"
    max_len=512; what="the LCM COMMAND decoder" ;;
  *) echo "FAIL: unknown fuzz target $target"; exit 1 ;;
esac
set +e
# A fixed seed and run count make the CI run reproducible (the time bound only caps a slow machine);
# exploratory fuzzing: run the binary by hand without -seed/-runs.
"$out/fuzzer" -seed=20261213 -runs=${runs:-${CDPR_FUZZ_RUNS:-5000000}} -max_total_time="$seconds" -max_len=$max_len \
  -print_final_stats=1 -artifact_prefix="$out/" "$out/corpus" > "$out/fuzz.log" 2>&1
rc=$?
set -e
grep -E "runtime error|ERROR|SUMMARY|artifact|stat::" "$out/fuzz.log" | tail -n 12
if [ $rc -ne 0 ]; then
  echo "fuzz: FAIL ($target, exit $rc; the crashing input is in $out/, add it to tests/fuzz/ once fixed)"
  exit $rc
fi
echo "fuzz: PASS (libFuzzer on $what, $(sed -n 's/^stat::number_of_executed_units: *//p' "$out/fuzz.log") inputs within ${seconds} s, no crash)"
