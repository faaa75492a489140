#!/usr/bin/env bash
# Builds and runs every test: unit, integration, the bare-metal cross-build check and the benchmark
# smoke run. The integration tests read the authors' experiments from ../shared/data when present.
# Usage: tools/scripts/run-tests.sh [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$top/build}
cd "$build"
ctest --output-on-failure -j"$(nproc)" --timeout 900
