#!/usr/bin/env bash
# Installs what cdpr-uacdpr needs on Debian 12 (as root, or with sudo) and configures + builds it.
# Usage: tools/scripts/setup.sh [BUILD_DIR]     (default: build/)
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libceres-dev
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi binutils-arm-none-eabi
  gnuplot-nox
  qemu-system-x86 qemu-system-arm busybox-static cpio can-utils xz-utils python3
  clang libfuzzer-14-dev libclang-rt-14-dev clang-format-14 iproute2
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev default-jdk-headless libjchart2d-java
  libinih-dev python3-venv
  python3-matplotlib python3-numpy python3-cryptography xvfb
  libsodium-dev
  libglpk-dev glpk-utils
  systemd adduser stress-ng faketime
)
missing=()
for p in "${packages[@]}"; do
  grep -q "install ok installed" <<<"$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# A project-local virtual environment with pinned PyPI packages (nothing installed system-wide): the
# interop tests' peer, an independent CANopen stack (python-canopen with python-can), and the
# Foxglove bridge's (tools/foxglove): Foxglove's SDK, LCM's Python bindings, the MCAP reader with its
# protobuf decoder, a WebSocket client, and matplotlib for the comparison picture.
venv="$top/.venv"
pins=(canopen==2.4.1 python-can==4.6.1
  foxglove-sdk==0.30.3 lcm==1.5.3 mcap==1.6.0 mcap-protobuf-support==0.6.0 protobuf==7.37.1
  websockets==17.4 matplotlib==3.10.9)
have_pins='import sys
from importlib.metadata import version
sys.exit(any(version(n) != v for n, v in (p.split("==") for p in sys.argv[1:])))'
if ! "$venv/bin/python" -c "$have_pins" "${pins[@]}" 2>/dev/null; then
  echo "installing ${pins[*]} into $venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "${pins[@]}"
fi
cmake -S "$top" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr
cmake --build "$build" -j"$(nproc)"
