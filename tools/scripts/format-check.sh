#!/usr/bin/env bash
# The format check (CTest "format_check"): C++ sources must be formatted by clang-format-14 with the
# project's .clang-format.
#
# Scope, the one switch: `listed` checks the files of the list below (the code formatted so far);
# `tree` checks every C++ file under lib/ host/ targets/ tools/ tests/ examples/. The tree is
# reformatted in one commit (tools/scripts/format-check.sh --tree --fix); that commit sets scope=tree.
scope=listed
tree_dirs=(lib host targets tools tests examples)
listed=('examples/*.cpp' 'host/estimation/*.cpp' 'host/identification/*.cpp' 'host/include/cdpr/host/estimation/*.hpp'
  'host/include/cdpr/host/identification/*.hpp' tests/fuzz/robot_file_fuzz.cpp tests/fuzz/lcm_command_fuzz.cpp
  tools/cdpr/estimate_command.cpp tools/cdpr/ident_command.cpp tools/cdpr/check_command.cpp
  tests/rules/fixtures/functions.cpp 'host/auth/*.cpp' 'host/include/cdpr/host/auth/*.hpp'
  host/include/cdpr/host/lcm/move_bounds.hpp tools/cdpr/keygen_command.cpp tools/lcm/cdpr_command.cpp
  tests/unit/command_auth_test.cpp tests/integration/command_bounds_test.cpp 'host/app/*.cpp'
  tests/integration/command_listener_test.cpp tests/lcm/command_probe.cpp
  'host/include/cdpr/host/app/*.hpp' host/can/bus_cycle.cpp host/include/cdpr/host/can/bus_cycle.hpp
  host/include/cdpr/host/control/control_loop.hpp host/lcm/lcm_observer.cpp host/include/cdpr/host/lcm/lcm_observer.hpp
  host/sim/simulation.cpp host/include/cdpr/host/sim/simulation.hpp 'lib/include/cdpr/winch/*.hpp' 'lib/src/winch/*.cpp'
  'targets/host-sim/*.?pp' 'targets/winch-controller/*.?pp'
  'host/canopen/*.cpp' 'host/include/cdpr/host/canopen/*.hpp'
  host/sim/virtual_drive_objects.cpp host/include/cdpr/host/sim/virtual_drive_objects.hpp tools/cdpr/dcf_command.cpp
  tests/unit/canopen_files_test.cpp targets/cdpr-drives/main.cpp)  # patterns, relative to the repository root
#
# Usage: tools/scripts/format-check.sh [--tree | --listed] [--fix]
#   --tree / --listed   this scope instead of the default above; --fix formats the files instead
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top"
fix=0
for arg in "$@"; do
  case "$arg" in
    --fix) fix=1 ;;
    --tree) scope=tree ;;
    --listed) scope=listed ;;
    *) echo "usage: $0 [--tree | --listed] [--fix]"; exit 2 ;;
  esac
done
command -v clang-format-14 >/dev/null || { echo "FAIL: clang-format-14 is not installed"; exit 1; }
if [ "$scope" = tree ]; then
  mapfile -t files < <(find "${tree_dirs[@]}" -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) | sort)
else
  files=()
  for pattern in "${listed[@]}"; do files+=($pattern); done  # (unquoted: the glob expands here)
fi
[ ${#files[@]} -gt 0 ] || { echo "format check: FAIL (no files in scope $scope)"; exit 1; }
if [ $fix = 1 ]; then
  clang-format-14 -i "${files[@]}"
  echo "format check: formatted ${#files[@]} files (scope $scope)"
  exit 0
fi
report=$(mktemp)
trap 'rm -f "$report"' EXIT
if ! clang-format-14 --dry-run --Werror "${files[@]}" 2> "$report"; then
  # every file that differs, then the first differences
  bad=$(awk -F: '/: error: code should be clang-formatted/ && !seen[$1]++ {print $1}' "$report")
  echo "$bad" | sed 's/^/  unformatted: /'
  sed -n '1,20p' "$report"
  echo "format check: FAIL ($(wc -l <<<"$bad") of ${#files[@]} files in scope $scope; run tools/scripts/format-check.sh$([ $scope = tree ] && echo ' --tree') --fix)"
  exit 1
fi
echo "format check: PASS (${#files[@]} files under .clang-format, scope $scope)"
