#!/usr/bin/env bash
# The format check (CTest "format_check"): the directories under the project's .clang-format must be
# formatted by it (clang-format-14). Older code joins this list as it is touched; new code starts in it.
# Usage: tools/scripts/format-check.sh [--fix]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top"
command -v clang-format-14 >/dev/null || { echo "FAIL: clang-format-14 is not installed"; exit 1; }
files=$(ls examples/*.cpp host/estimation/*.cpp host/identification/*.cpp host/include/cdpr/host/estimation/*.hpp \
  host/include/cdpr/host/identification/*.hpp tests/fuzz/robot_file_fuzz.cpp tests/fuzz/lcm_command_fuzz.cpp \
  tools/cdpr/estimate_command.cpp tools/cdpr/ident_command.cpp tools/cdpr/check_command.cpp)
if [ "${1:-}" = "--fix" ]; then clang-format-14 -i $files; exit 0; fi
if ! clang-format-14 --dry-run --Werror $files 2> /tmp/cdpr-format.$$; then
  head -n 20 /tmp/cdpr-format.$$; rm -f /tmp/cdpr-format.$$
  echo "format check: FAIL (run tools/scripts/format-check.sh --fix)"; exit 1
fi
rm -f /tmp/cdpr-format.$$
echo "format check: PASS ($(echo $files | wc -w) files under .clang-format)"
