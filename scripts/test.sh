#!/usr/bin/env bash
# Sets up, builds and runs every test (CTest: the Catch2 runner at 1, 2 and 3 ranks and the
# tool-level cases). This is what .ci/run calls.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure --no-tests=error -j"$(nproc)"
