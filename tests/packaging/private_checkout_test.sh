#!/usr/bin/env bash
# The suite passes wherever the checkout lives (issue 40): CI may clone under root's home directory,
# which is 0700, so a test that runs a program as another user must not need that user to enter the
# source or the build tree.
#  1. Only the tests named below switch user (setpriv, runuser, su, sudo -u): a new one must be added
#     here, so that it is run from a private checkout too.
#  2. Those tests run with the source and the build tree seen under a 0700 directory (bind mounts in a
#     private mount namespace; the machine's own mounts are never touched) and must still pass.
# Usage: private_checkout_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
switching=(tests/packaging/service_unit_test.sh tests/packaging/realtime_limits_test.sh)

# 1. Which tests switch user.
found=$(cd "$src" && grep -rlE '(^|[^[:alnum:]_-])(setpriv|runuser|sudo -u|su -[cs])([^[:alnum:]_-]|$)' tests \
  --include='*.sh' --include='*.py' --include='*.cpp' --include='*.txt' | grep -v "private_checkout_test.sh" | sort || true)
expected=$(printf '%s\n' "${switching[@]}" | sort)
if [ "$found" != "$expected" ]; then
  echo "FAIL: the tests that run a program as another user are not the ones this test checks:"
  diff <(echo "$expected") <(echo "$found") || true
  exit 1
fi
echo "private checkout: ${#switching[@]} tests switch user: ${switching[*]}"

if [ "$(id -u)" != 0 ] || ! unshare -m true 2> /dev/null; then
  echo "SKIP: needs root and a private mount namespace to show the checkout under a 0700 directory"; exit 77
fi

# 2. The same tests from a checkout under a 0700 directory.
home=$(mktemp -d "${TMPDIR:-/tmp}/cdpr-private-home.XXXXXX"); trap 'rm -rf "$home"' EXIT
chmod 0700 "$home"
mkdir -p "$home/checkout" "$home/build"
cat > "$home/inside.sh" << INSIDE
set -euo pipefail
mount --make-rprivate /
mount --bind "$src" "$home/checkout"
mount --bind "$build" "$home/build"
stat -c 'private home: %A %U %n' "$home"
rc=0
for t in ${switching[*]}; do
  r=0; bash "$home/checkout/\$t" "$home/build" "$home/checkout" > "$home/\$(basename \$t).out" 2>&1 || r=\$?
  echo "\$t: exit \$r"; [ \$r = 0 ] || [ \$r = 77 ] || rc=1
done
exit \$rc
INSIDE
rc=0; unshare -m bash "$home/inside.sh" > "$home/inside.out" 2>&1 || rc=$?
cat "$home/inside.out"
for t in "${switching[@]}"; do
  out="$home/$(basename "$t").out"
  if ! grep -q "^$t: exit 0$" "$home/inside.out"; then
    echo "--- $t from the private checkout:"; cat "$out"
  fi
  grep -qE '^SKIP|^  *SKIP' "$out" && echo "  ($t skipped there: $(grep -m1 SKIP "$out"))"
done
[ "$rc" = 0 ] || { echo "FAIL: a test that switches user fails when the checkout is under a 0700 directory"; exit 1; }
echo "private checkout: PASS (source and build under a 0700 directory: ${switching[*]} pass)"
