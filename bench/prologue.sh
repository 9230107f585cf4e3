# Sourced by every benchmark (bench/NAME): the paths, the tools, and the JSON record.
#   root, build: the clone and its build folder ($BUILD_DIR, else build/)
#   tools, drivers: the executables; $REMESH_BIN names a frozen copy of build/tools (then nothing
#     is built: a long run is not disturbed by a rebuild; $REMESH_BENCH_BIN the drivers', and
#     $REMESH_BENCH_COMMIT the commit they were built from), else the project is built first
#   work: build/bench-data/NAME, kept between runs (generated meshes are reused)
#   run RANKS CMD...: CMD under MPICH on RANKS ranks; now, since T0: wall seconds;
#   regeneration_seconds: Gmsh regenerating the demo case, the reference of the ratios
#   record: the Python helper bench/record.py writes bench/results/NAME.json, which
#     bench/report turns into docs/benchmarks.md
set -euo pipefail
bench_name=$(basename "$0")
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
if [ -n "${REMESH_BIN:-}" ]; then
  tools=$REMESH_BIN
else
  "$root/scripts/build.sh" >/dev/null
  tools=$build/tools
fi
drivers=${REMESH_BENCH_BIN:-$build/bench}
work=$build/bench-data/$bench_name
mkdir -p "$work"
export PYTHONPATH="$root/bench${PYTHONPATH:+:$PYTHONPATH}"
export REMESH_BENCH_NAME=$bench_name REMESH_BENCH_COMMAND="bench/$bench_name${*:+ $*}" REMESH_ROOT=$root
run() { n=$1; shift; mpiexec.mpich -n "$n" "$@"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.3f", b - a }'; }
# regeneration_seconds REFINE RANKS ALGORITHM: Gmsh regenerating the demo case at REFINE (HXT or
# Delaunay on RANKS threads) $REGENERATIONS times (default 3; Gmsh's time varies by half from run
# to run here), the seconds of each, space-separated.
regeneration_seconds() {
  local times= k start
  for k in $(seq 1 "${REGENERATIONS:-3}"); do
    start=$(now)
    gmsh -3 -nt "$2" -format msh22 -setnumber refine "$1" -setnumber algorithm3d "$([ "$3" = HXT ] && echo 10 || echo 1)" \
      "$root/data/store.geo" -o "$work/regenerated.msh" >"$work/regenerated.log" 2>&1 ||
      { tail -5 "$work/regenerated.log" >&2; return 1; }
    times="$times $(since "$start")"
  done
  rm -f "$work/regenerated.msh"
  echo $times
}
