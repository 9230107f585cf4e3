#!/usr/bin/env bash
# Installs what is missing (scripts/setup.sh), then configures and builds into build/ (or $BUILD_DIR).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
scotch=$("$root/scripts/setup.sh" | tail -n 1)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPTSCOTCH_ROOT="$scotch" >"$root/.cmake-configure.log" 2>&1 ||
  { cat "$root/.cmake-configure.log" >&2; exit 1; }
cmake --build "$build" -j"$(nproc)"
