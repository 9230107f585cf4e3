#!/usr/bin/env bash
# Sets up, builds and runs the main job on the embedded demo case (data/store.msh), as far as
# the cycle exists today: split into one piece per rank and check; then move the store (a drop
# with nose-down pitch that tangles the mesh), mark what must be remeshed (quality, validity,
# size, intersections after the motion), colour the regions and repartition so that each lies
# on one rank. Outputs go to out/demo/ (or $OUT_DIR), each stage's .pvtu ready for ParaView.
#   scripts/demo.sh [RANKS]     (default 2)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT_DIR:-$root/out/demo}
ranks=${1:-2}
"$root/scripts/build.sh" >/dev/null
mkdir -p "$out"
tools=$build/tools
run() { mpiexec.mpich -n "$ranks" "$@"; }
run "$tools/remesh-split" -i "$root/data/store.msh" -o "$out/store.pvtu" --stats "$out/split.json"
run "$tools/remesh-check" -i "$out/store.pvtu" --stats "$out/check.json"
run "$tools/remesh-move" -i "$out/store.pvtu" -o "$out/moved.pvtu" --patch 3 --translate 0 0 -0.12 \
  --rotate 6 0 1 0 --about 1.5 0 0 --stats "$out/move.json"
run "$tools/remesh-mark" -i "$out/moved.pvtu" -o "$out/marked.pvtu" --motion --stats "$out/mark.json"
run "$tools/remesh-colour" -i "$out/marked.pvtu" -o "$out/coloured.pvtu" --stats "$out/colour.json"
run "$tools/remesh-repartition" -i "$out/coloured.pvtu" -o "$out/local.pvtu" --stats "$out/repartition.json"
echo "demo: outputs in $out (store, moved, marked, coloured, local .pvtu; figures in the .json files)"
echo "demo: remesh-fill and remesh-merge, which repair the tangled mesh, are not built yet"
