#!/usr/bin/env bash
# blocked_stdout_test.py inside a private network namespace (multicast on loopback only).
# Usage: blocked_stdout_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exec unshare -n bash -c 'ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo &&
  exec python3 "$0" "$1" "$2"' "$here/blocked_stdout_test.py" "$(cd "$1" && pwd)" "$(cd "$2" && pwd)"
