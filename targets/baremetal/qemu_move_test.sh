#!/usr/bin/env bash
# The paper's move on an emulated Cortex-M7 (CTest "baremetal_qemu_move", label baremetal): cross-builds
# paper_move.cpp for QEMU's mps2-an500 board, runs it there (semihosting: its report on stdout, its exit
# code QEMU's; -icount: instructions counted), runs the same program built natively, and compares the
# two reports (compare_runs.py: identical frames and events, lengths within 1e-9 m). Before, the
# image's soft-float check (soft_float_check.sh); after, the chip's figures against their limits
# (check_figures.py: instructions per period, stack high-water marks, static RAM).
# Skips (exit 77) only when qemu-system-arm is absent.
# Usage: targets/baremetal/qemu_move_test.sh BAREMETAL_BUILD_DIR HOST_PROGRAM OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1 host_program=$2 out=$3
if ! command -v qemu-system-arm >/dev/null; then
  echo "SKIP: qemu-system-arm is not installed (Debian package qemu-system-arm; tools/scripts/setup.sh installs it)"
  exit 77
fi
command -v arm-none-eabi-g++ >/dev/null || { echo "FAIL: arm-none-eabi-g++ is not installed (gcc-arm-none-eabi)"; exit 1; }
mkdir -p "$out"
cmake -S "$here" -B "$build" -DCMAKE_TOOLCHAIN_FILE="$here/cortex-m7.cmake" >/dev/null
cmake --build "$build" -j2 --target cdpr_paper_move_mps2.elf >/dev/null
elf="$build/cdpr_paper_move_mps2.elf"
"$here/soft_float_check.sh" --self-test
"$here/soft_float_check.sh" "$elf"

# shift=3: every instruction advances the virtual clock by 8 ns (SysTick's 25 MHz: 5 per tick).
start=$(date +%s%N)
rc=0
timeout 600 qemu-system-arm -machine mps2-an500 -cpu cortex-m7 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -icount shift=3,align=off,sleep=off \
  -kernel "$elf" >"$out/target.txt" 2>"$out/qemu.err" || rc=$?
end=$(date +%s%N)
grep -E '^# ' "$out/target.txt" || true
echo "qemu run: exit $rc, $(((end - start) / 1000000)) ms wall"
if [ "$rc" -ne 0 ]; then
  echo "FAIL: the emulated firmware exited with $rc"; tail -5 "$out/target.txt" "$out/qemu.err"
  exit 1
fi
"$host_program" >"$out/host.txt" || { echo "FAIL: the host run exited with $?"; exit 1; }
grep -q '^# arrived' "$out/target.txt" || { echo "FAIL: the emulated run did not arrive"; exit 1; }
python3 "$here/compare_runs.py" "$out/host.txt" "$out/target.txt"
python3 "$here/compare_runs.py" --self-test "$out/host.txt" "$out/target.txt" | sed 's/^/  /'
python3 "$here/check_figures.py" "$out/target.txt"
python3 "$here/check_figures.py" --self-test | sed 's/^/  /'
echo "qemu move: PASS"
