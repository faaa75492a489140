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
  qemu-system-x86 busybox-static cpio can-utils xz-utils python3
  clang libfuzzer-14-dev libclang-rt-14-dev clang-format-14 iproute2
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev default-jdk-headless libjchart2d-java
  libinih-dev python3-venv
  python3-matplotlib python3-numpy xvfb
  libsodium-dev
  libglpk-dev glpk-utils
  systemd adduser stress-ng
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
# The interop tests' peer, an independent CANopen stack (python-canopen with python-can, from PyPI),
# in a project-local virtual environment: nothing is installed system-wide.
venv="$top/.venv"
if ! "$venv/bin/python" -c 'import canopen, can, sys; sys.exit(canopen.__version__ != "2.4.1")' 2>/dev/null; then
  echo "installing python-canopen 2.4.1 and python-can into $venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check canopen==2.4.1 python-can==4.6.1
fi
cmake -S "$top" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr
cmake --build "$build" -j"$(nproc)"
