#!/usr/bin/env bash
# Sets up, builds and runs the embedded demo case (data/store.msh): first one cycle, split into
# one piece per rank and check; move the store (a drop with pitch that tangles the mesh); one
# remesh-cycle run: mark what must be remeshed (quality, validity, size, intersections after
# the motion), colour the regions, repartition so that each lies on one rank with room to grow,
# cut the holes out and fill them (Gmsh, boundary kept exactly), merge, balance; and check that
# the result is valid. Outputs go to out/demo/ (or $OUT_DIR), each stage's mesh kept in
# out/demo/stages/ as <stage>.pvtu, ready for ParaView. Then
# the main job: pipelines/store-separation.sh, 20 time steps into out/separation/ (or
# $SEPARATION_DIR), with separation.pvd for ParaView. Last, the adaptation run (paper Figure 5):
# pipelines/adapt.sh, a point source added at the store's nose and removed again, walls remeshed
# on the CAD, into out/adapt/ (or $ADAPT_DIR).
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
run "$tools/remesh-cycle" -i "$out/moved.pvtu" -o "$out/cycled.pvtu" --keep "$out/stages" --stats "$out/cycle.json"
run "$tools/remesh-check" -i "$out/cycled.pvtu" --stats "$out/check-cycled.json"
echo "demo: outputs in $out (store, moved, cycled .pvtu; every stage's mesh in stages/; figures in the .json files)"
# The main job: the store separation, a motion and a cycle per time step.
REMESH_BIN=$tools "$root/pipelines/store-separation.sh" -n "$ranks" --steps 20 --out "${SEPARATION_DIR:-$root/out/separation}"
# A changed size specification, walls included: a source at the nose added, then removed.
REMESH_BIN=$tools "$root/pipelines/adapt.sh" -n "$ranks" --out "${ADAPT_DIR:-$root/out/adapt}"
