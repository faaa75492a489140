#!/usr/bin/env bash
# The bare-metal build check (CTest label "baremetal"): cross-builds lib/ and a program that calls
# IK, equilibrium and modal analysis for a Cortex-M7 with -fno-exceptions -fno-rtti, then fails if
# the objects reference, or the linked image contains, any heap, exception or I/O symbol.
# Usage: targets/baremetal/check.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build-baremetal}
command -v arm-none-eabi-g++ >/dev/null || { echo "FAIL: arm-none-eabi-g++ is not installed (gcc-arm-none-eabi)"; exit 1; }
cmake -S "$here" -B "$build" -DCMAKE_TOOLCHAIN_FILE="$here/cortex-m7.cmake" >/dev/null
cmake --build "$build" -j2 >/dev/null
elf="$build/cdpr_baremetal.elf"

# Symbols that lib/ and main need from outside themselves, before the C library is linked in.
objects=$(find "$build/lib" "$build/CMakeFiles/cdpr_baremetal.elf.dir" -name '*.obj')
defined=$(arm-none-eabi-nm --defined-only $objects | awk 'NF==3 {print $3}' | sort -u)
undefined=$(arm-none-eabi-nm -u $objects | awk 'NF==2 {print $2}' | sort -u | comm -23 - <(echo "$defined"))
# The linker script's symbols (used by startup.cpp) are not library references.
undefined=$(echo "$undefined" | grep -vE '^(_data_load|_data_start|_data_end|_bss_start|_bss_end|_stack_top|__init_array_start|__init_array_end)$' || true)
forbidden='^(malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|_Znwj|_Znaj|_ZdlPv|_ZdaPv|_ZdlPvj|_ZdaPvj|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_end_catch|__gxx_personality_v0|_Unwind_Resume|__cxa_guard_acquire|__cxa_pure_virtual|printf|puts|fopen|fwrite|_write|abort|__assert_func)$'
bad=$(echo "$undefined" | grep -E "$forbidden" || true)
echo "lib/ + main reference from outside: $(echo $undefined)"
if [ -n "$bad" ]; then
  echo "FAIL: the firmware references heap/exception/IO symbols: $(echo $bad)"
  exit 1
fi
# And the linked image must not have pulled any in.
image_bad=$(arm-none-eabi-nm "$elf" | awk '{print $NF}' | grep -E '^(malloc|_malloc_r|free|_free_r|_sbrk|_sbrk_r|_Znwj|_Znaj|__cxa_throw|__cxa_allocate_exception)$' || true)
if [ -n "$image_bad" ]; then
  echo "FAIL: the linked image contains: $(echo $image_bad)"
  exit 1
fi
echo "sizes (bytes):"
arm-none-eabi-size "$elf"
echo "largest stack frames (bytes, function):"
frames=$(find "$build" -name '*.su' -exec cat {} + | sort -t$'\t' -k2 -n -r)
echo "$frames" | awk -F'\t' 'NR <= 3 {sub(/^[^:]*:[0-9]+:[0-9]+:/, "", $1); print "  " $2 "  " $1}'
echo "baremetal check: PASS (Cortex-M7, -fno-exceptions -fno-rtti, no heap, exception or I/O symbol)"
