#!/usr/bin/env bash
# Sets up, builds and runs the main job on the embedded demo case (data/store.msh): split it
# into one piece per rank and check the result. Outputs go to out/demo/ (or $OUT_DIR), ready
# for ParaView: open out/demo/store.pvtu.
#   scripts/demo.sh [RANKS]     (default 2)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT_DIR:-$root/out/demo}
ranks=${1:-2}
"$root/scripts/build.sh" >/dev/null
mkdir -p "$out"
mpiexec.mpich -n "$ranks" "$build/tools/remesh-split" -i "$root/data/store.msh" -o "$out/store.pvtu" --stats "$out/split.json"
mpiexec.mpich -n "$ranks" "$build/tools/remesh-check" -i "$out/store.pvtu" --stats "$out/check.json"
echo "demo: wrote $out/store.pvtu ($ranks pieces); figures in $out/split.json and $out/check.json"
