#!/usr/bin/env bash
# The format check (CTest "format_check"): every C++ file under lib/ host/ targets/ tools/ tests/
# examples/ must be formatted by clang-format-14 with the project's .clang-format.
#
# Usage: tools/scripts/format-check.sh [--fix]     --fix formats the files instead of checking them
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top"
fix=0
for arg in "$@"; do
  case "$arg" in
    --fix) fix=1 ;;
    *) echo "usage: $0 [--fix]"; exit 2 ;;
  esac
done
command -v clang-format-14 >/dev/null || { echo "FAIL: clang-format-14 is not installed"; exit 1; }
tree_dirs=(lib host targets tools tests examples)
mapfile -t files < <(find "${tree_dirs[@]}" -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) | sort)
[ ${#files[@]} -gt 0 ] || { echo "format check: FAIL (no C++ files under ${tree_dirs[*]})"; exit 1; }
if [ $fix = 1 ]; then
  clang-format-14 -i "${files[@]}"
  echo "format check: formatted ${#files[@]} files"
  exit 0
fi
report=$(mktemp)
trap 'rm -f "$report"' EXIT
if ! clang-format-14 --dry-run --Werror "${files[@]}" 2> "$report"; then
  # every file that differs, then the first differences
  bad=$(awk -F: '/: error: code should be clang-formatted/ && !seen[$1]++ {print $1}' "$report")
  echo "$bad" | sed 's/^/  unformatted: /'
  sed -n '1,20p' "$report"
  echo "format check: FAIL ($(wc -l <<<"$bad") of ${#files[@]} files; run tools/scripts/format-check.sh --fix)"
  exit 1
fi
echo "format check: PASS (${#files[@]} files under .clang-format: ${tree_dirs[*]})"
