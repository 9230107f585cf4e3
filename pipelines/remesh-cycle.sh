#!/bin/sh
# One remeshing cycle on a moved mesh: mark -> colour -> repartition -> fill -> merge -> balance.
# Each stage is a separate MPI run that reads the previous stage's files; the input is never
# touched, and OUT appears only when every stage has succeeded. When mark finds nothing to
# remesh the cycle goes straight to balance (mesh motion alone). When remesh-repartition split
# a region across ranks, the tets around its cut go through colour, repartition, fill and
# merge again before balance (cut-* stages), and if that pass split again, once more without
# splitting (cut2-* stages), as in remesh-cycle.
#
#   remesh-cycle.sh IN.pvtu OUT.pvtu [-n RANKS] [--keep DIR] [--size-spec SPEC]
#                   [--max-enlarge N] [--margin N] [--split-above F] [--split-min-parts K]
#                   [--split-min-tets N] [--filler gmsh|cgal] [--size-factor F] [--fill-threads N]
#
# --max-enlarge, --filler, --size-factor and --fill-threads go to remesh-fill, --margin and
# the --split-* options to remesh-repartition
# (defaults: theirs; a margin below the enlargements can make a fill fail where it reaches
# another rank).
# RANKS must equal IN's piece count (default: that count). --keep DIR leaves every stage's
# output and --stats file in DIR for ParaView; otherwise they go to a temporary folder beside
# OUT that is removed. The tools are taken from $REMESH_BIN, else from build/tools beside this
# script. Prints one line per stage (what it did, seconds); stops at the first failing stage
# with that stage's message and exit status.
set -eu
usage() {
  echo "usage: remesh-cycle.sh IN.pvtu OUT.pvtu [-n RANKS] [--keep DIR] [--size-spec SPEC] [--max-enlarge N] [--margin N]" \
    "[--split-above F] [--split-min-parts K] [--split-min-tets N] [--filler gmsh|cgal] [--size-factor F]" \
    "[--fill-threads N]" >&2
  exit 2
}
[ $# -ge 2 ] || usage
in=$1 out=$2
shift 2
ranks= keep= spec= fill_options= margin_option= split_options=
while [ $# -gt 0 ]; do
  case $1 in
    -n) [ $# -ge 2 ] || usage; ranks=$2; shift 2 ;;
    --keep) [ $# -ge 2 ] || usage; keep=$2; shift 2 ;;
    --size-spec) [ $# -ge 2 ] || usage; spec=$2; shift 2 ;;
    --max-enlarge | --filler | --size-factor | --fill-threads) [ $# -ge 2 ] || usage; fill_options="$fill_options $1 $2"; shift 2 ;;
    --margin) [ $# -ge 2 ] || usage; margin_option="$1 $2"; shift 2 ;;
    --split-above | --split-min-parts | --split-min-tets) [ $# -ge 2 ] || usage; split_options="$split_options $1 $2"; shift 2 ;;
    *) usage ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
bin=${REMESH_BIN:-$here/../build/tools}
[ -f "$in" ] || { echo "remesh-cycle: $in: cannot open (missing or unreadable)" >&2; exit 1; }
pieces=$(grep -c '<Piece ' "$in" || true)
[ -n "$ranks" ] || ranks=$pieces
if [ -n "$keep" ]; then
  mkdir -p "$keep"
  work=$keep
else
  work=$(mktemp -d "$(dirname "$out")/.remesh-cycle.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi

# stage NAME TOOL ARGS...: runs one tool, prints its summary line and the seconds it took.
stage() {
  name=$1 tool=$2
  shift 2
  start=$(date +%s.%N)
  status=0
  mpiexec.mpich -n "$ranks" "$bin/$tool" "$@" >"$work/$name.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    grep -h 'error' "$work/$name.log" >&2 || cat "$work/$name.log" >&2
    echo "remesh-cycle: stopped at $name" >&2
    exit "$status"
  fi
  seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
  summary=$(grep "^$tool: " "$work/$name.log" | grep -v "^$tool: [a-z]* *[0-9.]* s " | tail -n 1 | sed "s/^$tool: //")
  printf '%-12s %7s s  %s\n' "$name" "$seconds" "$summary"
}

spec_option=
[ -z "$spec" ] || spec_option="--size-spec $spec"
motion=
grep -q 'Name="Displacement"' "$in" && motion=--motion
# shellcheck disable=SC2086 # the options are words
stage mark remesh-mark -i "$in" -o "$work/marked.pvtu" $motion $spec_option --stats "$work/mark.json"
if grep -q '"marked": 0,' "$work/mark.json"; then
  stage balance remesh-balance -i "$work/marked.pvtu" -o "$out" --stats "$work/balance.json"
  exit 0
fi
stage colour remesh-colour -i "$work/marked.pvtu" -o "$work/coloured.pvtu" --stats "$work/colour.json"
# shellcheck disable=SC2086
stage repartition remesh-repartition -i "$work/coloured.pvtu" -o "$work/local.pvtu" $margin_option $split_options \
  --stats "$work/repartition.json"
# shellcheck disable=SC2086
stage fill remesh-fill -i "$work/local.pvtu" -o "$work/filled.pvtu" $spec_option $fill_options --stats "$work/fill.json"
stage merge remesh-merge -i "$work/filled.pvtu" -o "$work/merged.pvtu" --stats "$work/merge.json"
merged=$work/merged.pvtu
# A region was split across ranks: the tets around its cut are remeshed again (remesh-cycle's
# passes over the cuts); the last pass splits nothing, so it leaves no cut behind.
for pass in cut cut2; do
  grep -q 'Name="RegionCut"' "$merged" || break
  pass_split=$split_options
  [ "$pass" = cut2 ] && pass_split="--split-above 0 --own-margins"
  stage $pass-mark remesh-mark --near-cuts -i "$merged" -o "$work/$pass-marked.pvtu" --stats "$work/$pass-mark.json"
  stage $pass-colour remesh-colour -i "$work/$pass-marked.pvtu" -o "$work/$pass-coloured.pvtu" \
    --stats "$work/$pass-colour.json"
  # shellcheck disable=SC2086
  stage $pass-repartition remesh-repartition -i "$work/$pass-coloured.pvtu" -o "$work/$pass-local.pvtu" \
    $margin_option $pass_split --stats "$work/$pass-repartition.json"
  # shellcheck disable=SC2086
  stage $pass-fill remesh-fill -i "$work/$pass-local.pvtu" -o "$work/$pass-filled.pvtu" $spec_option $fill_options \
    --stats "$work/$pass-fill.json"
  stage $pass-merge remesh-merge -i "$work/$pass-filled.pvtu" -o "$work/$pass-merged.pvtu" --stats "$work/$pass-merge.json"
  merged=$work/$pass-merged.pvtu
done
stage balance remesh-balance -i "$merged" -o "$out" --stats "$work/balance.json"
