#!/bin/sh
# Adaptation to a changed size specification (the paper's Figure 5), walls included: the store's
# spacing (data/store-size.json) gains a point source at the store's nose of a quarter of the
# size there; remesh-cycle with --remesh-walls --geometry data/store.geo cuts out what no longer
# fits, remeshes the nose's wall triangles on the CAD, and fills the holes against them. Then the
# source is removed again and the same cycles coarsen the nose back. Every mesh is checked
# (remesh-check) and measured against its spec (remesh-mark --remesh-walls: tets and wall
# triangles off size); one line per cycle, every stage's JSON in OUT.
#
#   adapt.sh [-n RANKS] [--cycles K] [--out DIR] [--mesh MESH --geometry CAD --size-spec SPEC
#            --source X Y Z SIZE INNER OUTER]
#
# Defaults: 2 ranks, 2 cycles with the source and 2 without it, out/adapt, data/store.msh,
# data/store.geo and a source at the nose tip (0, 0, 0) of size 0.0154 (the store patch's 0.0615 / 4)
# within 0.12 of it, blending to the rest by 0.4. The tools come from $REMESH_BIN, else
# build/tools beside this script. Exit status 1 if a mesh is invalid or a tool fails.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
bin=${REMESH_BIN:-$root/build/tools}
ranks=2 cycles=2 out=$root/out/adapt mesh=$root/data/store.msh geometry=$root/data/store.geo
spec=$root/data/store-size.json source="0 0 0 0.0154 0.12 0.4"
usage() {
  echo "usage: adapt.sh [-n RANKS] [--cycles K] [--out DIR] [--mesh MESH --geometry CAD --size-spec SPEC" \
    "--source X Y Z SIZE INNER OUTER]" >&2
  exit 2
}
while [ $# -gt 0 ]; do
  case $1 in
    -n) [ $# -ge 2 ] || usage; ranks=$2; shift 2 ;;
    --cycles) [ $# -ge 2 ] || usage; cycles=$2; shift 2 ;;
    --out) [ $# -ge 2 ] || usage; out=$2; shift 2 ;;
    --mesh) [ $# -ge 2 ] || usage; mesh=$2; shift 2 ;;
    --geometry) [ $# -ge 2 ] || usage; geometry=$2; shift 2 ;;
    --size-spec) [ $# -ge 2 ] || usage; spec=$2; shift 2 ;;
    --source) [ $# -ge 7 ] || usage; source="$2 $3 $4 $5 $6 $7"; shift 7 ;;
    *) usage ;;
  esac
done
for f in "$mesh" "$geometry" "$spec"; do
  [ -f "$f" ] || { echo "adapt: $f: cannot open (missing or unreadable)" >&2; exit 1; }
done
mkdir -p "$out"
run() { mpiexec.mpich -n "$ranks" "$@"; }
figure() { python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
for key in sys.argv[2].split("."):
    d = d.get(key, "-") if isinstance(d, dict) else "-"
print(d if not isinstance(d, float) else "%.4g" % d)' "$1" "$2"; }

# The spec with the source: the original's sources and one more.
finer=$out/with-source.json
python3 - "$spec" "$finer" $source <<'EOF'
import json, sys
spec = json.load(open(sys.argv[1]))
x, y, z, size, inner, outer = map(float, sys.argv[3:9])
spec.setdefault("sources", []).append({"type": "point", "at": [x, y, z], "size": size, "inner": inner, "outer": outer})
json.dump(spec, open(sys.argv[2], "w"), indent=2)
EOF

run "$bin/remesh-split" -i "$mesh" -o "$out/mesh_0.pvtu" >/dev/null
run "$bin/remesh-check" -i "$out/mesh_0.pvtu" --stats "$out/check_0.json" >/dev/null
run "$bin/remesh-mark" -i "$out/mesh_0.pvtu" -o "$out/conform.pvtu" --size-spec "$finer" --remesh-walls \
  --stats "$out/conform_0.json" >/dev/null
table=$out/cycles.txt
printf '%5s %-9s %8s %9s %8s %9s %10s %10s %10s %10s %9s %6s\n' cycle source tets triangles marked walls_new \
  wall_conf wall_dist vol_change off_tets off_walls valid | tee "$table"
printf '%5s %-9s %8s %9s %8s %9s %10s %10s %10s %10s %9s %6s\n' 0 - "$(figure "$out/check_0.json" tets)" \
  "$(figure "$out/check_0.json" boundary_triangles)" - - - - - "$(figure "$out/conform_0.json" size)" \
  "$(figure "$out/conform_0.json" wall_triangles)" yes | tee -a "$table"
k=1
total=$((2 * cycles))
while [ "$k" -le "$total" ]; do
  if [ "$k" -le "$cycles" ]; then now=$finer label=added; else now=$spec label=removed; fi
  run "$bin/remesh-cycle" -i "$out/mesh_$((k - 1)).pvtu" -o "$out/mesh_$k.pvtu" --size-spec "$now" \
    --remesh-walls --geometry "$geometry" --stats "$out/cycle_$k.json" >"$out/cycle_$k.log"
  valid=yes
  run "$bin/remesh-check" -i "$out/mesh_$k.pvtu" --stats "$out/check_$k.json" >/dev/null || valid=no
  run "$bin/remesh-mark" -i "$out/mesh_$k.pvtu" -o "$out/conform.pvtu" --size-spec "$now" --remesh-walls \
    --stats "$out/conform_$k.json" >/dev/null
  c=$out/cycle_$k.json
  printf '%5s %-9s %8s %9s %8s %9s %10s %10s %10s %10s %9s %6s\n' "$k" "$label" "$(figure "$out/check_$k.json" tets)" \
    "$(figure "$out/check_$k.json" boundary_triangles)" "$(figure "$c" stages.mark.marked)" \
    "$(figure "$c" stages.fill.wall_triangles_made)" "$(figure "$c" stages.fill.wall_size_conformity)" \
    "$(figure "$c" stages.fill.wall_max_distance)" "$(figure "$c" stages.fill.max_volume_change)" \
    "$(figure "$out/conform_$k.json" size)" "$(figure "$out/conform_$k.json" wall_triangles)" "$valid" | tee -a "$table"
  [ "$valid" = yes ] || { echo "adapt: cycle $k left an invalid mesh: $out/mesh_$k.pvtu" >&2; exit 1; }
  k=$((k + 1))
done
rm -f "$out"/conform.pvtu "$out"/conform_*.vtu
