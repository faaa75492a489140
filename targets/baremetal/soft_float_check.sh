#!/usr/bin/env bash
# No software floating point where the chip has its own: the firmware is built for the Cortex-M7's
# double-precision FPU (-mfpu=fpv5-d16 -mfloat-abi=hard), so every double add, multiply, divide,
# compare and 32-bit conversion is one FPU instruction. Fails when the image calls one of libgcc's
# soft-float double helpers for them (__aeabi_dadd ...). The FPU has no 64-bit integer conversion:
# those helpers (__aeabi_l2d, ul2d, d2lz, d2ulz) are allowed and their callers listed. (libgcc keeps
# __aeabi_dadd in the object that holds ul2d, so its symbol is in the image: what counts is a call.)
# --self-test: the same double add built for a single-precision FPU (fpv5-sp-d16) must be caught.
# Usage: targets/baremetal/soft_float_check.sh IMAGE.elf | --self-test
set -euo pipefail
arithmetic='__aeabi_(dadd|dsub|drsub|dmul|ddiv|drdiv|dneg|dcmp[a-z]*|cdcmp[a-z]*|cdrcmp[a-z]*|d2f|f2d|i2d|ui2d|d2iz|d2uiz)|__(add|sub|mul|div|neg)df3|__(eq|ne|lt|le|gt|ge|un)df2|__(extendsfdf2|truncdfsf2|floatsidf|floatunsidf|fixdfsi|fixunsdfsi)'
conversions='__aeabi_(l2d|ul2d|d2lz|d2ulz)'

calls() {  # "caller -> helper" for every bl/b to a helper matching $2 in image $1 (not helper to helper)
  arm-none-eabi-objdump -d -C "$1" | awk -v re="^<($2)>\$" -v helper="^<($arithmetic|$conversions)>:\$" '
    /^[0-9a-f]+ <.*>:$/ { fn = substr($0, index($0, "<")); own = fn ~ helper; next }
    !own && $NF ~ re && $0 ~ /\tb(l|\.w|)?(eq|ne|cs|cc|mi|pl|hi|ls|ge|lt|gt|le)?(\.w|\.n)?\t/ { print fn " -> " $NF }' | sort | uniq -c
}

if [ "${1:-}" = --self-test ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  echo 'double f(double a, double b) { return a + b; }' >"$work/f.c"
  arm-none-eabi-gcc -O2 -mcpu=cortex-m7 -mthumb -mfpu=fpv5-sp-d16 -mfloat-abi=hard -c "$work/f.c" -o "$work/f.o"
  found=$(calls "$work/f.o" "$arithmetic")
  [ -n "$found" ] || { echo "FAIL: self-test: a double add for a single-precision FPU was not caught"; exit 1; }
  echo "soft-float self-test: caught $(echo $found)"
  exit 0
fi
image=$1
bad=$(calls "$image" "$arithmetic")
if [ -n "$bad" ]; then
  echo "FAIL: the firmware calls soft-float double helpers (built for -mfpu=fpv5-d16):"
  echo "$bad"
  exit 1
fi
echo "soft-float check: no call to a soft-float double helper (FPU fpv5-d16, double precision, hard ABI)"
echo "64-bit integer conversions (no FPU instruction), callers:"
calls "$image" "$conversions" | sed 's/^/  /'
