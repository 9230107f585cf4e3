#!/bin/sh
# The demo: a store released from under a pylon drops and pitches along a prescribed
# trajectory. Every time step moves the store (remesh-move, standing in for the flow solver)
# and runs one remeshing cycle, which remeshes only where mark finds something and otherwise
# leaves the moved mesh as it is (mesh motion alone): the remesh-cycle executable, the whole
# cycle in one MPI run on the mesh in memory, or with --stages remesh-cycle.sh, one tool per
# stage through files (every stage's mesh kept in OUT/cycle, for debugging). After every step
# the mesh is checked (remesh-check); one line per step, a summary at the end, and a ParaView
# time series OUT/separation.pvd of all steps.
#
#   store-separation.sh [-n RANKS] [--steps K] [--trajectory FILE] [--out DIR] [--stages]
#                       [--mesh MESH --centre X Z]          (another case: its body is patch 3)
#                       [--size-spec SPEC] [--max-enlarge N] [--margin N] [--filler gmsh|cgal]
#                       [--size-factor F] [--grow N]        (passed to the cycle)
#
# Defaults: 2 ranks, 150 steps, data/store-trajectory.txt (one line per step: dx dy dz pitch;
# a trajectory shorter than K is repeated from its start), out/separation, and the size
# specification data/store-size.json: store.geo's spacing written as distances to the store
# and aircraft patches, so that it moves with the store (`--size-spec none`: the nodes'
# MeshSize instead, which the store drags along: +61% tets over 150 steps). The tools come
# from $REMESH_BIN, else build/tools beside this script. --mesh runs the same on another mesh
# whose moving body is patch 3, pitching about (X, 0, Z) as it moves (default data/store.msh,
# the store's centre 1.5 0); give --size-spec for it, or none.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
bin=${REMESH_BIN:-$root/build/tools}
ranks=2 steps=150 trajectory=$root/data/store-trajectory.txt out=$root/out/separation
spec=$root/data/store-size.json mesh=$root/data/store.msh centre_x=1.5 centre_z=0.0
usage() {
  echo "usage: store-separation.sh [-n RANKS] [--steps K] [--trajectory FILE] [--out DIR] [--stages] [--mesh MESH --centre X Z]" \
    "[--size-spec SPEC]" \
    "[--max-enlarge N] [--margin N] [--filler gmsh|cgal] [--size-factor F] [--grow N]" >&2
  exit 2
}
cycle_options= stages=no
while [ $# -gt 0 ]; do
  case $1 in
    -n) [ $# -ge 2 ] || usage; ranks=$2; shift 2 ;;
    --steps) [ $# -ge 2 ] || usage; steps=$2; shift 2 ;;
    --trajectory) [ $# -ge 2 ] || usage; trajectory=$2; shift 2 ;;
    --mesh) [ $# -ge 2 ] || usage; mesh=$2; shift 2 ;;
    --centre) [ $# -ge 3 ] || usage; centre_x=$2 centre_z=$3; shift 3 ;;
    --out) [ $# -ge 2 ] || usage; out=$2; shift 2 ;;
    --stages) stages=yes; shift ;;
    --size-spec) [ $# -ge 2 ] || usage; spec=$2; shift 2 ;;
    --max-enlarge | --margin | --filler | --size-factor | --grow) [ $# -ge 2 ] || usage; cycle_options="$cycle_options $1 $2"; shift 2 ;;
    *) usage ;;
  esac
done
[ -f "$trajectory" ] || { echo "store-separation: $trajectory: cannot open (missing or unreadable)" >&2; exit 1; }
if [ "$spec" != none ]; then
  [ -f "$spec" ] || { echo "store-separation: $spec: cannot open (missing or unreadable)" >&2; exit 1; }
  cycle_options="$cycle_options --size-spec $spec"
fi
motions=$(grep -v '^[[:space:]]*#' "$trajectory" | grep -c '[0-9]' || true)
[ "$motions" -gt 0 ] || { echo "store-separation: $trajectory: no motion lines (dx dy dz pitch)" >&2; exit 1; }
mkdir -p "$out"
run() { mpiexec.mpich -n "$ranks" "$@"; }
figure() { python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
for key in sys.argv[2].split("."):
    d = d[key]
print(d)' "$1" "$2"; }

run "$bin/remesh-split" -i "$mesh" -o "$out/step_0.pvtu" --stats "$out/split.json" >/dev/null
run "$bin/remesh-check" -i "$out/step_0.pvtu" --stats "$out/check_0.json" >/dev/null
table=$out/steps.txt
printf '%4s %8s %8s %7s %9s %8s %8s %8s %8s %6s\n' step marked remeshed regions imbalance remesh_s min_dih nodes tets \
  valid | tee "$table"
printf '%4s %8s %8s %7s %9s %8s %8.2f %8s %8s %6s\n' 0 - - - - - "$(figure "$out/check_0.json" quality.min_dihedral_deg)" \
  "$(figure "$out/check_0.json" nodes)" "$(figure "$out/check_0.json" tets)" yes | tee -a "$table"
step=1
while [ "$step" -le "$steps" ]; do
  line=$(grep -v '^[[:space:]]*#' "$trajectory" | grep '[0-9]' | sed -n "$(( (step - 1) % motions + 1 ))p")
  set -- $line
  dx=$1 dy=$2 dz=$3 pitch=$4
  previous=$out/step_$((step - 1)).pvtu
  run "$bin/remesh-move" -i "$previous" -o "$out/moved.pvtu" --patch 3 --translate "$dx" "$dy" "$dz" \
    --rotate "$pitch" 0 1 0 --about "$centre_x" 0 "$centre_z" >/dev/null
  start=$(date +%s.%N)
  # shellcheck disable=SC2086 # the options are words
  if [ "$stages" = yes ]; then
    "$here/remesh-cycle.sh" "$out/moved.pvtu" "$out/step_$step.pvtu" -n "$ranks" --keep "$out/cycle" $cycle_options \
      >"$out/cycle_$step.log"
  else
    run "$bin/remesh-cycle" -i "$out/moved.pvtu" -o "$out/step_$step.pvtu" --stats "$out/cycle_$step.json" \
      $cycle_options >"$out/cycle_$step.log" ||
      { echo "store-separation: step $step: the cycle failed (see $out/cycle_$step.log)" >&2; exit 1; }
  fi
  seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
  run "$bin/remesh-check" -i "$out/step_$step.pvtu" --stats "$out/check_$step.json" >/dev/null ||
    { echo "store-separation: step $step: the mesh is not valid (see $out/check_$step.json)" >&2; exit 1; }
  if [ "$stages" = yes ]; then
    marked=$(figure "$out/cycle/mark.json" marked)
    regions=0 remeshed=0
    [ "$marked" = 0 ] || regions=$(figure "$out/cycle/colour.json" regions)
    [ "$marked" = 0 ] || remeshed=$(figure "$out/cycle/fill.json" tets_in)
    imbalance=$(figure "$out/cycle/balance.json" tet_imbalance_after)
  else
    marked=$(figure "$out/cycle_$step.json" stages.mark.marked)
    regions=0 remeshed=0
    [ "$marked" = 0 ] || regions=$(figure "$out/cycle_$step.json" stages.colour.regions)
    [ "$marked" = 0 ] || remeshed=$(figure "$out/cycle_$step.json" stages.fill.tets_in)
    imbalance=$(figure "$out/cycle_$step.json" stages.balance.tet_imbalance_after)
  fi
  printf '%4s %8s %8s %7s %9.3f %8s %8.2f %8s %8s %6s\n' "$step" "$marked" "$remeshed" "$regions" "$imbalance" \
    "$seconds" \
    "$(figure "$out/check_$step.json" quality.min_dihedral_deg)" "$(figure "$out/check_$step.json" nodes)" \
    "$(figure "$out/check_$step.json" tets)" yes | tee -a "$table"
  [ "$stages" = no ] || rm -f "$out/cycle"/*.vtu "$out/cycle"/*.pvtu
  [ "$step" -le 1 ] || rm -f "$out"/moved_*.vtu
  centre_x=$(awk -v a="$centre_x" -v b="$dx" 'BEGIN { print a + b }')
  centre_z=$(awk -v a="$centre_z" -v b="$dz" 'BEGIN { print a + b }')
  step=$((step + 1))
done
rm -f "$out/moved.pvtu" "$out"/moved_*.vtu
{
  echo '<?xml version="1.0"?>'
  echo '<VTKFile type="Collection" version="0.1"><Collection>'
  s=0
  while [ "$s" -le "$steps" ]; do echo "<DataSet timestep=\"$s\" part=\"0\" file=\"step_$s.pvtu\"/>"; s=$((s + 1)); done
  echo '</Collection></VTKFile>'
} >"$out/separation.pvd.tmp"
mv "$out/separation.pvd.tmp" "$out/separation.pvd"
python3 - "$table" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])][1:]
first, last = rows[0], rows[-1]
steps = rows[1:]
remeshed = [int(r[2]) for r in steps if r[1] != "0"]
tets = [int(r[8]) / int(first[8]) - 1 for r in steps]
print(f"store-separation: {len(steps)} steps, {len(remeshed)} remeshed, all valid; nodes {first[7]} -> {last[7]}, "
      f"tets {first[8]} -> {last[8]} ({100 * min(tets):+.1f}% to {100 * max(tets):+.1f}%); tets remeshed per step "
      f"{statistics.median(remeshed or [0]):.0f} median, {max(remeshed or [0])} at most; min dihedral at the end "
      f"{last[6]} deg; remesh time {sum(float(r[5]) for r in steps):.1f} s")
PY
echo "store-separation: time series in $out/separation.pvd"
