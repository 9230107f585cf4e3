#!/usr/bin/env bash
# Sets up, builds and runs the embedded demo case (data/store.msh): first one cycle by hand, split into
# one piece per rank and check; move the store (a drop with pitch that tangles the
# mesh); mark what must be remeshed (quality, validity, size, intersections after the motion),
# colour the regions, repartition so that each lies on one rank with room to grow, cut the
# holes out and fill them (Gmsh, boundary kept exactly), merge, and check that the result is
# valid. Outputs go to out/demo/ (or $OUT_DIR), each stage's .pvtu ready for ParaView. Then
# the main job: pipelines/store-separation.sh, 20 time steps into out/separation/ (or
# $SEPARATION_DIR), with separation.pvd for ParaView.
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
run "$tools/remesh-fill" -i "$out/local.pvtu" -o "$out/filled.pvtu" --stats "$out/fill.json"
run "$tools/remesh-merge" -i "$out/filled.pvtu" -o "$out/merged.pvtu" --stats "$out/merge.json"
run "$tools/remesh-check" -i "$out/merged.pvtu" --stats "$out/check-merged.json"
echo "demo: outputs in $out (store, moved, marked, coloured, local, filled, merged .pvtu; figures in the .json files)"
# The main job: the store separation, a motion and a cycle per time step.
REMESH_BIN=$tools "$root/pipelines/store-separation.sh" -n "$ranks" --steps 20 --out "${SEPARATION_DIR:-$root/out/separation}"
