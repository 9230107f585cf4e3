#!/bin/sh
# Tool-level acceptance cases: the real executables on real files, as a user runs them.
#   sh tests/tools.sh CASE      (CTest sets REMESH_TOOLS, REMESH_DATA and MPIEXEC)
# Each case exits 0 when what it checks holds, non-zero with a message otherwise.
set -eu
case_name=$1
tools=${REMESH_TOOLS:?}
data=${REMESH_DATA:?}
tests=$(cd "$(dirname "$0")" && pwd)
mpiexec=${MPIEXEC:-mpiexec.mpich}
work=$(mktemp -d "${TMPDIR:-/tmp}/remesh-tools-$case_name.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"

fail() { echo "FAIL ($case_name): $*" >&2; exit 1; }
run() { n=$1; shift; tool=$1; shift; "$mpiexec" -n "$n" "$tools/$tool" "$@"; }

# Runs a tool that must fail: exit status 1, the expected text in its error, no output left.
expect_error() {
  text=$1; n=$2; shift 2
  status=0
  timeout 60 "$mpiexec" -n "$n" "$tools/$@" >out.log 2>err.log || status=$?
  [ "$status" -eq 1 ] || { cat out.log err.log >&2; fail "exit status $status, expected 1"; }
  grep -q -- "$text" err.log || { cat err.log >&2; fail "error does not say '$text'"; }
  [ "$(grep -c 'error' err.log)" -ge 1 ] || fail "no error line"
  [ ! -e result.pvtu ] || fail "an output was written"
  head -1 err.log >&2
}

# An ASCII piece: vtu FILE POINT_IDS CELL_IDS GHOSTS POINTS CONNECTIVITY OFFSETS TYPES
vtu() {
  np=$(echo "$2" | wc -w); nc=$(echo "$3" | wc -w)
  cat >"$1" <<XML
<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
<UnstructuredGrid><Piece NumberOfPoints="$np" NumberOfCells="$nc">
<PointData GlobalIds="GlobalPointIds"><DataArray type="Int64" Name="GlobalPointIds" format="ascii">$2</DataArray></PointData>
<CellData GlobalIds="GlobalCellIds"><DataArray type="Int64" Name="GlobalCellIds" format="ascii">$3</DataArray>
<DataArray type="UInt8" Name="vtkGhostType" format="ascii">$4</DataArray></CellData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">$5</DataArray></Points>
<Cells><DataArray type="Int64" Name="connectivity" format="ascii">$6</DataArray>
<DataArray type="Int64" Name="offsets" format="ascii">$7</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">$8</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>
XML
}

# pvtu FILE PIECE...
pvtu() {
  file=$1; shift
  {
    echo '<?xml version="1.0"?>'
    echo '<VTKFile type="PUnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">'
    echo '<PUnstructuredGrid GhostLevel="1"><PPointData><PDataArray type="Int64" Name="GlobalPointIds"/></PPointData>'
    echo '<PPoints><PDataArray type="Float64" NumberOfComponents="3"/></PPoints>'
    for p in "$@"; do echo "<Piece Source=\"$p\"/>"; done
    echo '</PUnstructuredGrid></VTKFile>'
  } >"$file"
}

# Two tets sharing a face: A = 0 1 2 3 (owned by piece 0), B = 1 2 3 4 (owned by piece 1).
P5="0 0 0  1 0 0  0 1 0  0 0 1  1 1 1"
two_pieces() {  # two_pieces GHOST_COORDS_OF_NODE_1_IN_PIECE_1 CELL_ID_OF_B
  p1=$(echo "$P5" | sed "s/^0 0 0  1 0 0/0 0 0  $1/")
  vtu a_0.vtu "0 1 2 3 4" "0 $2" "0 1" "$P5" "0 1 2 3 1 2 3 4" "4 8" "10 10"
  vtu a_1.vtu "0 1 2 3 4" "0 $2" "1 0" "$p1" "0 1 2 3 1 2 3 4" "4 8" "10 10"
  pvtu a.pvtu a_0.vtu a_1.vtu
}

split_store() {  # split_store RANKS NAME
  run "$1" remesh-split -i "$data/store.msh" -o "$2.pvtu" --stats "$2-split.json" >/dev/null
}

few_regions="--max-sliver 3.5 --no-size --grow 1"  # remesh-mark options: a few dozen small regions

figures() {  # the global figures of a check, one per line
  grep -E '"(nodes|tets|boundary_triangles|min_dihedral_deg|max_dihedral_deg|max_sliver|max_skewness|min_triangle_angle_deg)"' "$1"
}

case "$case_name" in
  split-check-1 | split-check-2 | split-check-3)
    n=${case_name##*-}
    split_store "$n" store
    run "$n" remesh-check -i store.pvtu --stats check.json | tee check.log
    grep -q '"valid": true' check.json || fail "check.json does not say valid"
    grep -q "remesh-check: valid" check.log || fail "no 'valid' line"
    [ "$(ls store_*.vtu | wc -l)" -eq "$n" ] || fail "expected $n pieces"
    grep -q '"inverted_tets": 0' store-split.json || fail "split reports inverted tets"
    ;;
  same-content)
    for n in 1 2 3; do
      split_store "$n" s$n
      run "$n" remesh-check -i s$n.pvtu --stats c$n.json >/dev/null
      figures c$n.json >f$n.txt
    done
    [ -s f1.txt ] || fail "no figures"
    cmp f1.txt f2.txt || fail "1 and 2 ranks differ"
    cmp f1.txt f3.txt || fail "1 and 3 ranks differ"
    ;;
  redistribute)
    split_store 2 two
    run 3 remesh-split -i two.pvtu -o three.pvtu >/dev/null
    run 3 remesh-check -i three.pvtu --stats c3.json >/dev/null
    run 2 remesh-check -i two.pvtu --stats c2.json >/dev/null
    figures c2.json >f2.txt
    figures c3.json >f3.txt
    cmp f2.txt f3.txt || fail "content changed on redistribution"
    grep -c "RemeshHistory" three_0.vtu >/dev/null || fail "no history"
    ;;
  empty-rank)
    # Two tets and their six boundary triangles on three ranks: one rank owns nothing.
    vtu tiny.vtu "0 1 2 3 4" "0 1 2 3 4 5 6 7" "0 0 0 0 0 0 0 0" "$P5" \
      "0 1 2 3 1 2 3 4 0 2 3 0 1 3 0 1 2 2 3 4 1 3 4 1 2 4" "4 8 11 14 17 20 23 26" "10 10 5 5 5 5 5 5"
    run 3 remesh-split -i tiny.vtu -o tiny3.pvtu --stats split.json >/dev/null
    grep -qE '"tets_per_piece": \[([0-9]+, )*0(, [0-9]+)*\]' split.json || fail "no rank was left empty"
    run 3 remesh-check -i tiny3.pvtu --stats c.json | tee check.log
    grep -q "remesh-check: valid" check.log || fail "the tiny mesh is not valid on 3 ranks"
    grep -q '"tets": 2' c.json || fail "tets lost"
    run 3 remesh-split -i tiny3.pvtu -o again.pvtu >/dev/null
    run 3 remesh-check -i again.pvtu >/dev/null || fail "resplitting with an empty piece failed"
    ;;
  missing-piece)
    split_store 2 m
    rm m_1.vtu
    expect_error "m_1.vtu: cannot open" 2 remesh-check -i m.pvtu
    expect_error "m_1.vtu: cannot open" 2 remesh-split -i m.pvtu -o result.pvtu
    ;;
  piece-outside)
    split_store 2 o
    sed 's|Source="o_1.vtu"|Source="../o_1.vtu"|' o.pvtu >outside.pvtu
    expect_error "leaves the folder" 2 remesh-check -i outside.pvtu
    expect_error "leaves the folder" 1 remesh-split -i outside.pvtu -o result.pvtu
    ;;
  truncated)
    split_store 2 t
    size=$(wc -c <t_1.vtu)
    head -c $((size / 2)) t_1.vtu >cut.vtu && mv cut.vtu t_1.vtu
    expect_error "t_1.vtu" 2 remesh-check -i t.pvtu
    expect_error "t_1.vtu" 3 remesh-split -i t.pvtu -o result.pvtu
    ;;
  no-point-ids)
    split_store 2 p
    sed 's/Name="GlobalPointIds"/Name="GlobalPointIdz"/; s/GlobalIds="GlobalPointIds"/GlobalIds="GlobalPointIdz"/' p_0.vtu >q.vtu
    mv q.vtu p_0.vtu
    expect_error "missing point array GlobalPointIds" 2 remesh-check -i p.pvtu
    ;;
  bad-connectivity)
    vtu b_0.vtu "0 1 2 3 4" "0 1" "0 0" "$P5" "0 1 2 3 1 2 3 9" "4 8" "10 10"
    pvtu b.pvtu b_0.vtu
    expect_error "refers to point 9, out of range" 1 remesh-check -i b.pvtu
    expect_error "refers to point 9, out of range" 2 remesh-split -i b.pvtu -o result.pvtu
    ;;
  non-finite)
    vtu n_0.vtu "0 1 2 3 4" "0 1" "0 0" "0 0 0  1 0 0  0 nan 0  0 0 1  1 1 1" "0 1 2 3 1 2 3 4" "4 8" "10 10"
    pvtu n.pvtu n_0.vtu
    expect_error "non-finite coordinate" 1 remesh-check -i n.pvtu
    ;;
  cell-type)
    vtu h_0.vtu "0 1 2 3 4 5 6 7" "0" "0" "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1" "0 1 2 3 4 5 6 7" "8" "12"
    pvtu h.pvtu h_0.vtu
    expect_error "unsupported cell type 12" 1 remesh-check -i h.pvtu
    expect_error "unsupported cell type 12" 2 remesh-split -i h_0.vtu -o result.pvtu
    ;;
  shared-node-differs)
    two_pieces "1 0 1e-9" 1
    expect_error "shared node 1 has coordinates" 2 remesh-check -i a.pvtu
    expect_error "shared node 1 has" 1 remesh-split -i a.pvtu -o result.pvtu
    ;;
  duplicate-cell-ids)
    vtu d_0.vtu "0 1 2 3 4" "5 5" "0 1" "$P5" "0 1 2 3 1 2 3 4" "4 8" "10 10"
    vtu d_1.vtu "0 1 2 3 4" "5 5" "1 0" "$P5" "0 1 2 3 1 2 3 4" "4 8" "10 10"
    pvtu d.pvtu d_0.vtu d_1.vtu
    expect_error "duplicate owned GlobalCellIds 5" 2 remesh-check -i d.pvtu
    ;;
  piece-count)
    split_store 2 c
    expect_error "has 2 pieces but the tool runs on 3 ranks" 3 remesh-check -i c.pvtu
    ;;
  mark-run)
    split_store 2 s
    cat >spec.json <<'JSON'
{"default": 1.6, "sources": [{"type": "segment", "from": [0, 0, 0], "to": [3, 0, 0], "size": 0.03, "inner": 0.3, "outer": 2.0}]}
JSON
    run 2 remesh-mark -i s.pvtu -o marked.pvtu --size-spec spec.json --grow 1 --stats mark.json | tee mark.log
    grep -q "remesh-mark: marked [1-9][0-9]* of [1-9][0-9]* tets" mark.log || fail "no summary line"
    grep -q '"size": [1-9]' mark.json || fail "the fine segment source marked nothing for size"
    grep -q 'Name="RemeshMark"' marked_0.vtu || fail "no RemeshMark array"
    grep -q 'Name="MeshSize"' marked_1.vtu || fail "no MeshSize array"
    run 2 remesh-check -i marked.pvtu >/dev/null || fail "the marked mesh does not check"
    # The same marks on 3 ranks.
    split_store 3 t
    run 3 remesh-mark -i t.pvtu -o marked3.pvtu --size-spec spec.json --grow 1 --stats mark3.json >/dev/null
    for key in marked quality invalid size grown; do
      [ "$(grep "\"$key\"" mark.json)" = "$(grep "\"$key\"" mark3.json)" ] || fail "$key differs between 2 and 3 ranks"
    done
    ;;
  mark-bad-spec)
    split_store 2 s
    echo '{"sources": []}' >nodefault.json
    expect_error "nodefault.json: size specification: missing field 'default'" 2 remesh-mark -i s.pvtu -o result.pvtu --size-spec nodefault.json
    echo '{"default": 1, "sources": [{"type": "point", "at": [0, 0, 0], "size": 0.1, "inner": 0.1}]}' >noouter.json
    expect_error "noouter.json: sources\[0\]: missing field 'outer'" 2 remesh-mark -i s.pvtu -o result.pvtu --size-spec noouter.json
    expect_error "missing.json: cannot open" 2 remesh-mark -i s.pvtu -o result.pvtu --size-spec missing.json
    echo '{"default": 1, "sources": [{"type": "patch", "patch": 9, "size": 0.1, "inner": 0.1, "outer": 1}]}' >nopatch.json
    expect_error "nopatch.json: patch 9 has no boundary triangles" 2 remesh-mark -i s.pvtu -o result.pvtu --size-spec nopatch.json
    # The demo's spacing (data/store-size.json: store.geo's fields as patch sources, times the
    # 1.2 by which Gmsh's edges overshoot what they are asked) is what the generated mesh has:
    # 5 of its 53,286 tets are off size (README).
    run 2 remesh-mark -i s.pvtu -o marked.pvtu --size-spec "$REMESH_DATA/store-size.json" --no-quality --grow 0 \
      --stats spec.json >/dev/null
    python3 -c 'import json, sys; n = json.load(open(sys.argv[1]))["size"]; assert n <= 5, n' spec.json ||
      fail "the demo mesh is off its own spacing: $(cat spec.json)"
    ;;
  mark-negative-size)
    split_store 2 s
    echo '{"default": 1, "sources": [{"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "size": -0.5, "inner": 0, "outer": 1}]}' >neg.json
    expect_error "neg.json: sources\[0\]: 'size' must be positive" 2 remesh-mark -i s.pvtu -o result.pvtu --size-spec neg.json
    ;;
  mark-no-displacement)
    split_store 2 s
    expect_error "s.pvtu: --motion and --max-volume-change need the point array Displacement" 2 remesh-mark -i s.pvtu -o result.pvtu --motion
    ;;
  move-mark-motion)
    # Tangle the demo case by moving the store, then find the overlaps: same on 1, 2, 3 ranks.
    for n in 1 2 3; do
      split_store "$n" s$n
      run "$n" remesh-move -i s$n.pvtu -o moved$n.pvtu --patch 3 --translate 0 0 -0.12 --rotate 6 0 1 0 --about 1.5 0 0 \
        --stats move$n.json | tail -n 1
      grep -q '"inverted_tets": [1-9]' move$n.json || fail "the motion inverted nothing"
      # A rigid motion of the whole store keeps its triangles' angles: no store face is left
      # in another patch (store.geo's patch selection).
      run "$n" remesh-check -i s$n.pvtu --stats ks$n.json >/dev/null
      run "$n" remesh-check -i moved$n.pvtu --stats km$n.json >/dev/null 2>&1 || true
      python3 -c 'import json, sys; a, b = (json.load(open(f))["quality"]["min_triangle_angle_deg"] for f in sys.argv[1:]); assert abs(a - b) < 1e-6, (a, b)' \
        ks$n.json km$n.json || fail "the store's motion distorted a boundary triangle"
      status=0
      run "$n" remesh-check -i moved$n.pvtu >/dev/null 2>&1 || status=$?
      [ "$status" -eq 1 ] || fail "the tangled mesh passes remesh-check"
      run "$n" remesh-mark -i moved$n.pvtu -o marked$n.pvtu --motion --grow 0 --stats mark$n.json | tail -n 1
      grep '"motion"\|"invalid"\|"marked"\|"intersecting_pairs"' mark$n.json | grep -v pairs >figures$n.txt
    done
    grep -q '"motion": [1-9]' mark1.json || fail "no intersection found"
    cmp figures1.txt figures2.txt || fail "1 and 2 ranks mark differently"
    cmp figures1.txt figures3.txt || fail "1 and 3 ranks mark differently"
    expect_error "no boundary triangle has patch 42" 2 remesh-move -i s2.pvtu -o result.pvtu --patch 42
    ;;
  colour-run)
    # The demo mesh's tets with lambda > 3.5, grown by one layer: a few dozen separate regions.
    for n in 1 2 3; do
      split_store "$n" s$n
      run "$n" remesh-mark -i s$n.pvtu -o m$n.pvtu $few_regions >/dev/null
      run "$n" remesh-colour -i m$n.pvtu -o c$n.pvtu --stats c$n.json | tail -n 1
      run "$n" remesh-check -i c$n.pvtu >/dev/null || fail "coloured mesh invalid on $n ranks"
      sed -n '/"regions"/,/"tool"/p' c$n.json | grep -v '"rounds"' >regions$n.txt
    done
    grep -q '"regions": [2-9]' c1.json || fail "expected several regions"
    cmp regions1.txt regions2.txt || fail "regions differ between 1 and 2 ranks"
    cmp regions1.txt regions3.txt || fail "regions differ between 1 and 3 ranks"
    grep -q 'Name="Region"' c2_0.vtu || fail "no Region array"
    expect_error "no cell array RemeshMark" 1 remesh-colour -i s1.pvtu -o result.pvtu
    ;;
  repartition-run)
    for n in 2 3; do
      split_store "$n" s$n
      run "$n" remesh-mark -i s$n.pvtu -o m$n.pvtu $few_regions >/dev/null
      run "$n" remesh-colour -i m$n.pvtu -o c$n.pvtu --stats c$n.json >/dev/null
      # Without a margin: dozens of small regions, free to spread.
      run "$n" remesh-repartition -i c$n.pvtu -o r$n.pvtu --margin 0 --stats r$n.json | tail -n 2
      python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["tet_imbalance"] < 1.1' r$n.json ||
        fail "tets not balanced on $n ranks"
      run "$n" remesh-check -i r$n.pvtu --stats k$n.json >/dev/null || fail "repartitioned mesh invalid"
      run "$n" remesh-check -i c$n.pvtu --stats kc$n.json >/dev/null
      figures kc$n.json >before.txt
      figures k$n.json >after.txt
      cmp before.txt after.txt || fail "repartitioning changed the mesh"
      run "$n" remesh-colour -i r$n.pvtu -o again$n.pvtu --stats again$n.json >/dev/null
      [ "$(grep '"regions"' c$n.json)" = "$(grep '"regions"' again$n.json)" ] || fail "regions changed"
    done
    run 2 remesh-repartition -i s2.pvtu -o result.pvtu 2>err.log && fail "accepted a mesh without Region" || true
    grep -q "no cell array Region" err.log || fail "no clear error for a missing Region"
    rm -f result.pvtu
    ;;
  balance-run)
    split_store 2 s
    run 2 remesh-check -i s.pvtu --stats k.json >/dev/null
    figures k.json >reference.txt
    run 2 remesh-balance -i s.pvtu -o same.pvtu --threshold 1.5 --stats same.json | tail -n 1
    grep -q '"repartitioned": false' same.json || fail "a balanced mesh was repartitioned"
    run 2 remesh-balance -i s.pvtu -o forced.pvtu --threshold 1.0 --stats forced.json | tail -n 1
    grep -q '"repartitioned": true' forced.json || fail "threshold 1.0 did not repartition"
    run 3 remesh-balance -i s.pvtu -o three.pvtu --stats three.json | tail -n 1
    python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["tet_imbalance_after"] < 1.1' three.json ||
      fail "3 ranks not balanced"
    for out in same forced; do
      run 2 remesh-check -i $out.pvtu --stats k$out.json >/dev/null || fail "$out.pvtu invalid"
      figures k$out.json | cmp - reference.txt || fail "$out.pvtu has other content"
    done
    run 3 remesh-check -i three.pvtu --stats kthree.json >/dev/null || fail "three.pvtu invalid"
    figures kthree.json | cmp - reference.txt || fail "three.pvtu has other content"
    ;;
  fill-merge-1 | fill-merge-2 | fill-merge-3)
    # The tangled demo through the whole cycle: valid, same volume, quality bounds on every tet.
    # Where repartition splits a region (the demo's stay whole with the defaults: below
    # --split-min-tets), the tets around the cut are remeshed again (remesh-mark --near-cuts).
    n=${case_name##*-}
    split_store "$n" s
    run "$n" remesh-move -i s.pvtu -o moved.pvtu --patch 3 --translate 0 0 -0.12 --rotate 6 0 1 0 --about 1.5 0 0 >/dev/null
    run "$n" remesh-check -i moved.pvtu --stats before.json >/dev/null 2>&1 && fail "the moved mesh is not tangled"
    run "$n" remesh-mark -i moved.pvtu -o marked.pvtu --motion >/dev/null
    run "$n" remesh-colour -i marked.pvtu -o coloured.pvtu >/dev/null
    run "$n" remesh-repartition -i coloured.pvtu -o local.pvtu >/dev/null
    run "$n" remesh-fill -i local.pvtu -o filled.pvtu --stats fill.json | tail -n 1
    grep -q '"regions": [1-9]' fill.json || fail "nothing filled"
    run "$n" remesh-merge -i filled.pvtu -o merged.pvtu --stats merge.json | tail -n 1
    final=merged
    if grep -q 'Name="RegionCut"' merged.pvtu; then
      [ "$n" -gt 1 ] || fail "a region split on one rank"
      run "$n" remesh-mark --near-cuts -i merged.pvtu -o cut-marked.pvtu >/dev/null
      run "$n" remesh-colour -i cut-marked.pvtu -o cut-coloured.pvtu >/dev/null
      run "$n" remesh-repartition -i cut-coloured.pvtu -o cut-local.pvtu >/dev/null
      run "$n" remesh-fill -i cut-local.pvtu -o cut-filled.pvtu --stats fill.json | tail -n 1
      run "$n" remesh-merge -i cut-filled.pvtu -o cut-merged.pvtu >/dev/null
      final=cut-merged
    fi
    run "$n" remesh-check -i $final.pvtu --stats after.json | tail -n 1
    grep -q '"valid": true' after.json || fail "the merged mesh is not valid"
    python3 - before.json after.json fill.json <<'PY' || fail "volume or quality off"
import json, sys
before, after, fill = (json.load(open(f)) for f in sys.argv[1:4])
v0, v1 = before["quality"]["volume"], after["quality"]["volume"]
assert abs(v1 - v0) <= 1e-9 * abs(v0), (v0, v1)
assert fill["max_lambda"] <= 5 and fill["max_kappa"] <= 10, fill
assert after["quality"]["max_sliver"] <= 5 and after["quality"]["max_skewness"] <= 10, after["quality"]
PY
    grep -q 'Name="Displacement"' ${final}_0.vtu || fail "Displacement dropped"
    # The filled mesh is an intermediate: only remesh-merge takes it.
    expect_error "negative id -1" "$n" remesh-check -i filled.pvtu
    ;;
  fill-cgal)
    # The CGAL filler on the small regions of a quality mark: every region filled, by CGAL
    # where it could, by Gmsh with CGAL's reason otherwise; the merged mesh valid.
    split_store 2 s
    run 2 remesh-mark -i s.pvtu -o marked.pvtu --max-sliver 3.5 --no-size --grow 1 >/dev/null
    run 2 remesh-colour -i marked.pvtu -o coloured.pvtu >/dev/null
    run 2 remesh-repartition -i coloured.pvtu -o local.pvtu >/dev/null
    run 2 remesh-fill -i local.pvtu -o filled.pvtu --filler cgal --stats fill.json | tail -n 1
    run 2 remesh-merge -i filled.pvtu -o merged.pvtu >/dev/null
    run 2 remesh-check -i merged.pvtu --stats after.json | tail -n 1
    grep -q '"valid": true' after.json || fail "the merged mesh is not valid"
    python3 - fill.json <<'PY' || fail "fillers not reported"
import json, sys
fill = json.load(open(sys.argv[1]))
regions = fill["region_list"]
assert regions and fill["filler"] == "cgal", fill["filler"]
assert fill["regions_filled_by_cgal"] == sum(r["filler"] == "cgal" for r in regions) >= 1, fill["regions_filled_by_cgal"]
for r in regions:
    assert (r["filler"], r["why"][:6]) in (("cgal", "chosen"), ("gmsh", "cgal: ")), (r["filler"], r["why"])
    assert 0 < r["mean_radius_ratio"] <= 1 and 0 <= r["size_conformity"] <= 1, r
PY
    ;;
  fill-fails)
    # Without the intersection check only the inverted tets are marked (the paper's Figure 2):
    # their holes are tangled and cannot be filled, and with no enlargement allowed the run
    # fails naming the region; nothing is written (enlargement, and keeping a valid fill past
    # the quality limits, are tested in tests/remesh_regions.cpp).
    split_store 2 s
    run 2 remesh-move -i s.pvtu -o moved.pvtu --patch 3 --translate 0 0 -0.12 --rotate 6 0 1 0 --about 1.5 0 0 >/dev/null
    run 2 remesh-mark -i moved.pvtu -o marked.pvtu --grow 0 --no-quality --no-size >/dev/null
    run 2 remesh-colour -i marked.pvtu -o coloured.pvtu >/dev/null
    run 2 remesh-repartition -i coloured.pvtu -o local.pvtu >/dev/null
    expect_error "no valid fill after 0 enlargements" 2 remesh-fill -i local.pvtu -o result.pvtu --max-enlarge 0
    grep -q "region [0-9]* ([0-9]* tets, box \[" err.log || fail "the error does not name the region, its size and place"
    expect_error "no cell array Region" 2 remesh-fill -i s.pvtu -o result.pvtu
    ;;
  other-geometry)
    # A mesh this project was not tuned on: data/wedge.geo (a sharp trailing edge, a fin thinner
    # than a cell, a gap under two cells high), whose Gmsh mesh already has tets past lambda 5.
    # Two steps, each a motion that inverts tets in the gap (the trailing edge ends 8 mm above
    # the ground) and a cycle with the defaults: valid every time, and a mark of the unmoved
    # result finds no quality mark.
    gmsh -3 -format msh22 -nt 1 "$data/wedge.geo" -o wedge.msh >gmsh.log 2>&1 || { tail -3 gmsh.log; fail "gmsh"; }
    run 2 remesh-split -i wedge.msh -o w0.pvtu >/dev/null
    run 2 remesh-check -i w0.pvtu --stats input.json >/dev/null
    python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["quality"]["max_sliver"] > 5' input.json ||
      fail "the wedge's own mesh has no tet past lambda 5: the case lost its point"
    pipelines=$data/../pipelines
    step=0
    for motion in "0 0 -0.02 3" "0.02 0 -0.008 2"; do
      set -- $motion
      run 2 remesh-move -i w$step.pvtu -o moved.pvtu --patch 3 --translate "$1" "$2" "$3" --rotate "$4" 0 1 0 \
        --about 0.5 0 0.1 --stats move.json >/dev/null
      grep -q '"inverted_tets": [1-9]' move.json || fail "step $step: the motion inverted nothing"
      REMESH_BIN=$tools "$pipelines/remesh-cycle.sh" moved.pvtu w$((step + 1)).pvtu -n 2 --keep k$step | tail -n 4
      step=$((step + 1))
      run 2 remesh-check -i w$step.pvtu >/dev/null || fail "step $step: the cycle's output is not valid"
    done
    run 2 remesh-mark -i w$step.pvtu -o again.pvtu --stats again.json >/dev/null
    grep -q '"quality": 0' again.json || fail "the remeshed wedge is marked for quality again"
    ;;
  scattered-quality)
    # Gmsh with its optimisation off leaves slivers all through the volume (as TetGen's -pq
    # does): each is cut out with the tets across its faces, not joined into one region; most
    # of the mesh stays; the result is valid and not marked again. The marks are the same every
    # run; what the fill removes is not: HXT's fills differ from run to run, and every retry
    # enlarges its region, so the fill's share is bounded looser than the marks'.
    gmsh -3 -format msh22 -nt 1 -setnumber optimize 0 "$data/wedge.geo" -o raw.msh >gmsh.log 2>&1 ||
      { tail -3 gmsh.log; fail "gmsh"; }
    run 2 remesh-split -i raw.msh -o raw.pvtu >/dev/null
    run 2 remesh-check -i raw.pvtu --stats input.json >/dev/null
    REMESH_BIN=$tools "$data/../pipelines/remesh-cycle.sh" raw.pvtu out.pvtu -n 2 --keep k | tail -n 4
    run 2 remesh-check -i out.pvtu >/dev/null || fail "the result is not valid"
    python3 - input.json k/mark.json k/colour.json k/fill.json <<'PY' || fail "the quality marks did not stay local"
import json, sys
given, mark, colour, fill = (json.load(open(f)) for f in sys.argv[1:])
tets = given["tets"]
assert given["quality"]["tets_above_max_sliver"] >= 50, given["quality"]
assert mark["quality"] >= 50, mark
assert colour["regions"] >= 20, colour["regions"]
assert colour["largest_region_tets"] < 0.02 * tets, colour["largest_region_tets"]
assert mark["marked"] <= 0.1 * tets, (mark["marked"], tets)
assert fill["tets_in"] <= 0.3 * tets, (fill["tets_in"], tets)
assert fill["regions_within_limits"] + fill["regions_accepted_no_worse"] + fill["regions_kept_as_they_were"] == fill["regions"]
PY
    run 2 remesh-mark -i out.pvtu -o again.pvtu --stats again.json >/dev/null
    grep -q '"quality": 0' again.json || fail "the remeshed mesh is marked for quality again"
    ;;
  pipelines)
    # One cycle by the pipeline, then two steps of the store separation: valid after each.
    pipelines=$data/../pipelines
    split_store 2 s
    run 2 remesh-move -i s.pvtu -o moved.pvtu --patch 3 --translate 0 0 -0.12 --rotate 6 0 1 0 --about 1.5 0 0 >/dev/null
    REMESH_BIN=$tools "$pipelines/remesh-cycle.sh" moved.pvtu cycled.pvtu -n 2 --margin 4 --max-enlarge 3 | tee cycle.log
    for stage in mark colour repartition fill merge balance; do
      grep -q "^$stage " cycle.log || fail "no line for $stage"
    done
    run 2 remesh-check -i cycled.pvtu >/dev/null || fail "the cycle's output is not valid"
    [ -z "$(ls -A . | grep '^\.remesh-cycle')" ] || fail "intermediates left behind"
    status=0
    REMESH_BIN=$tools "$pipelines/remesh-cycle.sh" missing.pvtu result.pvtu 2>err.log || status=$?
    [ "$status" -eq 1 ] && grep -q "missing.pvtu: cannot open" err.log || fail "a missing input is not reported"
    REMESH_BIN=$tools "$pipelines/store-separation.sh" -n 2 --steps 2 --out sep | tee sep.log
    grep -q "store-separation: 2 steps" sep.log || fail "no summary"
    grep -q 'file="step_2.pvtu"' sep/separation.pvd || fail "no time series"
    ;;
  cycle)
    # remesh-cycle: the header's sample run, and with --keep the same meshes as the tools write
    # from the same input (Delaunay: fills are deterministic), compared by content digest.
    split_store 2 s
    run 2 remesh-move -i s.pvtu -o moved.pvtu --patch 3 --translate 0 0 -0.05 --rotate 1.5 0 1 0 --about 1.5 0 0 >/dev/null
    run 2 remesh-cycle -i moved.pvtu -o next.pvtu --size-spec "$data/store-size.json" --stats cycle.json | tee cycle.log
    for tool in mark colour repartition fill merge balance; do
      grep -q "^remesh-$tool: " cycle.log || fail "no line for $tool"
    done
    tr -d ' \n' <cycle.json | grep -q '"stages":{"mark":{"tets"' || fail "no stage figures in the stats"
    run 2 remesh-check -i next.pvtu >/dev/null || fail "the cycle's output is not valid"
    run 2 remesh-cycle -i moved.pvtu -o kept.pvtu --algorithm delaunay --keep keep >/dev/null
    [ ! -e keep/fill.pvtu ] || [ -e keep/fill_1.vtu ] || fail "a kept mesh without its pieces"
    run 2 remesh-mark -i moved.pvtu -o mark.pvtu --motion >/dev/null
    run 2 remesh-colour -i mark.pvtu -o colour.pvtu >/dev/null
    run 2 remesh-repartition -i colour.pvtu -o repartition.pvtu >/dev/null
    run 2 remesh-fill -i repartition.pvtu -o fill.pvtu --algorithm delaunay >/dev/null
    run 2 remesh-merge -i fill.pvtu -o merge.pvtu >/dev/null
    stages="mark colour repartition merge"
    merged=merge
    if grep -q 'Name="RegionCut"' merge.pvtu; then  # the second pass over a split region's cut
      run 2 remesh-mark --near-cuts -i merge.pvtu -o cut-mark.pvtu >/dev/null
      run 2 remesh-colour -i cut-mark.pvtu -o cut-colour.pvtu >/dev/null
      run 2 remesh-repartition -i cut-colour.pvtu -o cut-repartition.pvtu >/dev/null
      run 2 remesh-fill -i cut-repartition.pvtu -o cut-fill.pvtu --algorithm delaunay >/dev/null
      run 2 remesh-merge -i cut-fill.pvtu -o cut-merge.pvtu >/dev/null
      stages="$stages cut-mark cut-colour cut-repartition cut-merge"
      merged=cut-merge
    fi
    run 2 remesh-balance -i $merged.pvtu -o balance.pvtu >/dev/null
    digest() { run 2 remesh-check -i "$1" --stats digest.json >/dev/null 2>&1 || true; grep -o '"content_digest": "[0-9a-f]*"' digest.json; }
    for stage in $stages balance; do
      [ "$(digest "keep/$stage.pvtu")" = "$(digest "$stage.pvtu")" ] || fail "$stage: the kept mesh differs from the tool's"
    done
    [ "$(digest kept.pvtu)" = "$(digest balance.pvtu)" ] || fail "the cycle's output differs from the tools'"
    # The library checks the options: a margin out of range is a usage error, nothing written.
    status=0
    run 2 remesh-cycle -i moved.pvtu -o result.pvtu --margin 50 2>err.log || status=$?
    [ "$status" -eq 2 ] && grep -q -- "--margin: 50 is not in \[0, 20\]" err.log || fail "a bad margin: status $status"
    [ ! -e result.pvtu ] || fail "an output was written"
    # A stage's error names the input and the stage.
    expect_error "s.pvtu: mark: --motion and --max-volume-change need the point array Displacement" 2 \
      remesh-cycle -i s.pvtu -o result.pvtu --max-volume-change 0.5
    ;;
  walls)
    # Wall remeshing: the sample runs of remesh-mark, remesh-fill and remesh-cycle with
    # --remesh-walls, the adaptation pipeline (a source added at the store's nose, then removed:
    # one cycle each way, valid, the walls refined on the CAD), a CAD of the far field alone
    # (the other patches keep to their own triangles), and the bad inputs: a CAD of another
    # body, a wrong --cad-scale, one Gmsh cannot read, --geometry without --remesh-walls.
    split_store 2 store
    python3 - "$data/store-size.json" finer.json <<'EOF2'
import json, sys
spec = json.load(open(sys.argv[1]))
spec["sources"].append({"type": "point", "at": [0, 0, 0], "size": 0.0154, "inner": 0.06, "outer": 0.3})
json.dump(spec, open(sys.argv[2], "w"))
EOF2
    run 2 remesh-mark -i store.pvtu -o marked.pvtu --size-spec finer.json --remesh-walls --stats mark.json >/dev/null
    python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["wall_triangles"] > 0' mark.json ||
      fail "no wall triangle marked for the finer spec"
    run 2 remesh-colour -i marked.pvtu -o coloured.pvtu >/dev/null
    run 2 remesh-repartition -i coloured.pvtu -o local.pvtu >/dev/null
    run 2 remesh-fill -i local.pvtu -o filled.pvtu --size-spec finer.json --remesh-walls --geometry "$data/store.geo" \
      --stats fill.json | tee fill.log
    grep -q "walls remeshed in [1-9][0-9]* regions" fill.log || fail "no walls remeshed"
    run 2 remesh-merge -i filled.pvtu -o merged.pvtu >/dev/null
    run 2 remesh-check -i merged.pvtu >/dev/null || fail "the merged mesh is not valid"
    run 2 remesh-cycle -i store.pvtu -o next.pvtu --size-spec finer.json --remesh-walls --geometry "$data/store.geo" >/dev/null
    run 2 remesh-check -i next.pvtu >/dev/null || fail "the cycle's output is not valid"
    REMESH_BIN=$tools sh "$data/../pipelines/adapt.sh" -n 2 --cycles 1 --out adapt --source 0 0 0 0.0154 0.06 0.3 |
      tee adapt.log
    [ "$(grep -c ' yes$' adapt.log)" -eq 3 ] || fail "adapt: not three valid meshes"
    python3 - adapt/conform_0.json adapt/conform_1.json adapt/cycle_1.json <<'EOF2' || fail "adapt: the walls were not remeshed to the spec on the CAD"
import json, sys
before, after, cycle = (json.load(open(f)) for f in sys.argv[1:4])
fill = cycle["stages"]["fill"]
# Off size against the finer spec before the cycle, none after it (or accepted as forced).
assert before["wall_triangles"] > 0 and after["wall_triangles"] == 0, (before["wall_triangles"], after["wall_triangles"])
assert fill["wall_triangles_made"] > 0 and fill["wall_max_distance"] < 1e-9, fill["wall_max_distance"]
EOF2
    grep -q "store.geo: scale 1 (found), patches by physical groups: 1 -> 6 faces" fill.log ||
      fail "the fill does not report the CAD's match"
    # A CAD of the far field alone, without physical groups: it serves the far field, the
    # aircraft and the store keep to their own triangles.
    printf 'SetFactory("OpenCASCADE");\nBox(1) = {-6, -6, -7, 16, 12, 11};\n' >far.geo
    run 2 remesh-fill -i local.pvtu -o far.pvtu --size-spec finer.json --remesh-walls --geometry far.geo >far.log
    grep -q "far.geo: scale 1 (found), patches by their walls: 1 -> 6 faces (worst .*); 2 -> own triangles (0 of" far.log ||
      fail "a CAD of the far field alone: $(grep far.geo far.log)"
    printf 'SetFactory("OpenCASCADE");\nBox(1) = {40, 40, 40, 1, 1, 1};\n' >elsewhere.geo
    expect_error "elsewhere.geo: no wall of the mesh lies on its faces (at any usual unit scale)" 2 remesh-fill \
      -i local.pvtu -o result.pvtu --remesh-walls --geometry elsewhere.geo
    expect_error "store.geo: no wall of the mesh lies on its faces (at --cad-scale 1000)" 2 remesh-cycle \
      -i store.pvtu -o result.pvtu --remesh-walls --geometry "$data/store.geo" --cad-scale 1000
    printf 'ISO-10303-21;\nnot a step file\n' >broken.step
    expect_error "broken.step: cannot be read as geometry" 2 remesh-cycle -i store.pvtu -o result.pvtu \
      --remesh-walls --geometry broken.step
    status=0
    run 2 remesh-fill -i local.pvtu -o result.pvtu --geometry "$data/store.geo" 2>err.log || status=$?
    [ "$status" -eq 2 ] && grep -q -- "--geometry requires --remesh-walls" err.log || fail "--geometry alone: status $status"
    ;;
  cad-step)
    # Walls on a STEP file made elsewhere, given as it comes: ../shared/cad's wing-fuselage
    # (two solids, B-spline faces, no physical groups, read in millimetres against a mesh in
    # metres). One cycle with a point source at the wing tip: the match finds the unit and the
    # aircraft's faces, leaves the far field (not in the CAD) to its own triangles, and the
    # walls near the tip are remeshed on the CAD; the same from a .brep of it. Another body's
    # CAD and a wrong --cad-scale are one-line errors.
    cad_dir=$data/../../shared/cad
    [ -f "$cad_dir/wing_fuselage.step" ] || fail "$cad_dir/wing_fuselage.step: missing (shared/ beside the clone)"
    gmsh -3 -format msh22 -nt 1 "$data/wing-fuselage.geo" -o wf.msh >gmsh.log 2>&1 || { tail -3 gmsh.log; fail "gmsh"; }
    run 2 remesh-split -i wf.msh -o wf.pvtu >/dev/null
    python3 - "$data/wing-fuselage-size.json" tip.json <<'EOF2'
import json, sys
spec = json.load(open(sys.argv[1]))
spec["sources"].append({"type": "point", "at": [0.1, 0.38, 0], "size": 0.006, "inner": 0.03, "outer": 0.1})
json.dump(spec, open(sys.argv[2], "w"))
EOF2
    run 2 remesh-cycle -i wf.pvtu -o next.pvtu --size-spec tip.json --remesh-walls \
      --geometry "$cad_dir/wing_fuselage.step" --stats cycle.json | tee cycle.log
    run 2 remesh-check -i next.pvtu >/dev/null || fail "the cycle's output is not valid"
    python3 - cycle.json <<'EOF2' || fail "the STEP's match or its walls"
import json, sys
fill = json.load(open(sys.argv[1]))["stages"]["fill"]
cad = {p["patch"]: p for p in fill["cad"]["patches"]}
assert fill["cad"]["scale"] == 0.001 and fill["cad"]["scale_found"], fill["cad"]
assert cad[1]["faces"] == [] and cad[1]["on_faces"] == 0, cad[1]
assert len(cad[2]["faces"]) >= 12 and cad[2]["on_faces"] >= 0.9 * cad[2]["samples"], cad[2]  # coarse at the leading edges
assert fill["wall_triangles_made"] > 0, fill["wall_triangles_made"]
assert fill["wall_max_distance"] < 1e-5, fill["wall_max_distance"]
EOF2
    # The same CAD as another tool writes it (OpenCASCADE's .brep, through Gmsh), no unit in it.
    gmsh -0 "$cad_dir/wing_fuselage.step" -o wf.brep >brep.log 2>&1 || { tail -3 brep.log; fail "gmsh -0"; }
    run 2 remesh-cycle -i wf.pvtu -o brep.pvtu --size-spec tip.json --remesh-walls --geometry wf.brep | tee brep-cycle.log
    grep -q "wf.brep: scale 0.001 (found), patches by their walls: 1 -> own triangles" brep-cycle.log ||
      fail "the .brep's match: $(grep wf.brep brep-cycle.log)"
    run 2 remesh-check -i brep.pvtu >/dev/null || fail "the cycle on the .brep is not valid"
    expect_error "turbine_blade_T106.step: no wall of the mesh lies on its faces" 2 remesh-cycle -i wf.pvtu \
      -o result.pvtu --remesh-walls --geometry "$cad_dir/turbine_blade_T106.step"
    expect_error "wing_fuselage.step: no wall of the mesh lies on its faces (at --cad-scale 1)" 2 remesh-cycle \
      -i wf.pvtu -o result.pvtu --remesh-walls --geometry "$cad_dir/wing_fuselage.step" --cad-scale 1
    ;;
  cad-iges)
    # Walls on an IGES body as commercial systems often export one: a single untrimmed rational
    # B-spline surface with a pole at each end (degenerate edges) and a seam, no solid, no
    # groups, in inches (tests/iges_sphere.py), against a mesh in metres of the same sphere in a
    # box. A point source at a pole: the match finds the unit and the face, the box keeps its
    # own triangles, the walls at the pole are remeshed, and every node of the sphere's
    # triangles is on the sphere (measured from the pieces against the radius, by tests/vtu.py).
    python3 "$tests/iges_sphere.py" sphere.igs 0.5
    cat >sphere.geo <<'EOF2'
SetFactory("OpenCASCADE");
Box(1) = {-2, -2, -2, 4, 4, 4};
Sphere(2) = {0, 0, 0, 0.5};
BooleanDifference{ Volume{1}; Delete; }{ Volume{2}; Delete; }
sphere() = Surface In BoundingBox{-0.6, -0.6, -0.6, 0.6, 0.6, 0.6};
far() = Boundary{ Volume{1}; };
far() -= sphere();
Physical Surface(1) = {far()};
Physical Surface(2) = {sphere()};
Physical Volume(1) = {1};
MeshSize{ PointsOf{ Volume{1}; } } = 0.5;
MeshSize{ PointsOf{ Surface{sphere()}; } } = 0.08;
EOF2
    gmsh -3 -format msh22 -nt 1 sphere.geo -o sphere.msh >gmsh.log 2>&1 || { tail -3 gmsh.log; fail "gmsh"; }
    run 2 remesh-split -i sphere.msh -o sphere.pvtu >/dev/null
    cat >pole.json <<'EOF2'
{"default": 0.5, "sources": [{"type": "patch", "patch": 2, "size": 0.08, "inner": 0.05, "outer": 1.0},
  {"type": "point", "at": [0, 0, 0.5], "size": 0.025, "inner": 0.15, "outer": 0.5}]}
EOF2
    run 2 remesh-cycle -i sphere.pvtu -o next.pvtu --size-spec pole.json --remesh-walls --geometry sphere.igs \
      --stats cycle.json | tee cycle.log
    grep -q "sphere.igs: scale 0.001 (found), patches by their walls: 1 -> own triangles (0 of [0-9]* on the CAD); 2 -> 1 face" \
      cycle.log || fail "the IGES's match: $(grep sphere.igs cycle.log)"
    run 2 remesh-check -i next.pvtu >/dev/null || fail "the cycle's output is not valid"
    python3 - "$tests" sphere.pvtu next.pvtu cycle.json <<'EOF2' || fail "the sphere's walls"
import json, math, sys
sys.path.insert(0, sys.argv[1])
from vtu import wall_triangles
def sphere_nodes(pvtu):
    return {gid: x for _, corners in wall_triangles(pvtu, 2) for gid, x in corners}
before, after = sphere_nodes(sys.argv[2]), sphere_nodes(sys.argv[3])
off = max(abs(math.dist(x, (0, 0, 0)) - 0.5) for x in after.values())
assert off < 1e-9, off
near_pole = lambda nodes: sum(1 for x in nodes.values() if math.dist(x, (0, 0, 0.5)) < 0.15)
assert near_pole(after) > 2 * near_pole(before), (near_pole(before), near_pole(after))
fill = json.load(open(sys.argv[4]))["stages"]["fill"]
assert fill["wall_triangles_made"] > fill["wall_triangles_replaced"] > 0, fill
EOF2
    ;;
  cad-junction)
    # Two solids that meet with no CAD curve between them, as wing_fuselage.step holds its wing:
    # a rod through a fuselage, meshed as one body in a box, its CAD the two cylinders apart.
    # A point source where they meet: the remeshed walls follow the line the two surfaces meet
    # along (new nodes on both cylinders, measured against their radii) instead of bridging
    # the corner with triangles from one surface to the other.
    cat >body.geo <<'EOF2'
SetFactory("OpenCASCADE");
Cylinder(1) = {-1, 0, 0, 2, 0, 0, 0.3};
Cylinder(2) = {0, -0.7, 0, 0, 1.4, 0, 0.1};
BooleanUnion(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
Box(4) = {-2.5, -2.5, -2.5, 5, 5, 5};
BooleanDifference(5) = { Volume{4}; Delete; }{ Volume{3}; Delete; };
body() = Surface In BoundingBox{-1.1, -0.8, -0.4, 1.1, 0.8, 0.4};
far() = Boundary{ Volume{5}; };
far() -= body();
Physical Surface(1) = {far()};
Physical Surface(2) = {body()};
Physical Volume(1) = {5};
MeshSize{ PointsOf{ Volume{5}; } } = 0.6;
MeshSize{ PointsOf{ Surface{body()}; } } = 0.06;
EOF2
    printf 'SetFactory("OpenCASCADE");\nCylinder(1) = {-1, 0, 0, 2, 0, 0, 0.3};\nCylinder(2) = {0, -0.7, 0, 0, 1.4, 0, 0.1};\n' >apart.geo
    cat >root.json <<'EOF2'
{"default": 0.6, "sources": [{"type": "patch", "patch": 2, "size": 0.06, "inner": 0.05, "outer": 1.5},
  {"type": "point", "at": [0, 0.283, 0.1], "size": 0.015, "inner": 0.1, "outer": 0.4}]}
EOF2
    gmsh -3 -format msh22 -nt 1 body.geo -o body.msh >gmsh.log 2>&1 || { tail -3 gmsh.log; fail "gmsh"; }
    run 2 remesh-split -i body.msh -o body.pvtu >/dev/null
    run 2 remesh-cycle -i body.pvtu -o next.pvtu --size-spec root.json --remesh-walls --geometry apart.geo | tee cycle.log
    grep -q "walls remeshed in [1-9]" cycle.log || fail "no wall remeshed"
    run 2 remesh-check -i next.pvtu >/dev/null || fail "the cycle's output is not valid"
    python3 - "$tests" body.pvtu next.pvtu <<'EOF2' || fail "the junction"
import math, sys
sys.path.insert(0, sys.argv[1])
from vtu import wall_triangles
rod = lambda x: abs(math.hypot(x[0], x[2]) - 0.1) < 1e-8
fuselage = lambda x: abs(math.hypot(x[1], x[2]) - 0.3) < 1e-8
def figures(pvtu):
    """Nodes on both cylinders near the source; owned triangles from one cylinder to the other."""
    both, bridging = set(), 0
    for owned, corners in wall_triangles(pvtu, 2):
        both |= {gid for gid, x in corners if rod(x) and fuselage(x) and math.dist(x, (0, 0.283, 0.1)) < 0.15}
        xs = [x for _, x in corners]
        bridging += owned and any(rod(x) and not fuselage(x) for x in xs) and any(fuselage(x) and not rod(x) for x in xs)
    return len(both), bridging
before, after = figures(sys.argv[2]), figures(sys.argv[3])
print("nodes on the junction near the source, triangles bridging it:", before, "->", after)
assert after[0] >= 3 * before[0], (before, after)
assert after[1] <= before[1], (before, after)
EOF2
    ;;
  fold)
    # A wing on a symmetry plane pitched rigidly 3 degrees (no --decay): the plane's triangles
    # at the root's trailing edge turn over; then the same with the STEP's aircraft. remesh-mark marks them (RemeshMark 32) and the
    # cycle repairs them in their plane without --remesh-walls: valid, every node of the plane
    # still on it (remesh-move --slide keeps the plane's own nodes in it too).
    gmsh -3 -format msh22 -nt 1 -setnumber h_wing 0.06 -setnumber h_edge 0.02 "$data/wing.geo" -o wing.msh \
      >gmsh.log 2>&1 || { tail -3 gmsh.log; fail "gmsh"; }
    run 2 remesh-split -i wing.msh -o wing.pvtu >/dev/null
    run 2 remesh-move -i wing.pvtu -o pitched.pvtu --patch 2 --rotate 3 0 1 0 --about 0.25 0 0 >/dev/null
    run 2 remesh-cycle -i pitched.pvtu -o next.pvtu --stats cycle.json | tee cycle.log
    grep -q "wall triangles folded by the motion" cycle.log || fail "no folded wall triangle marked"
    grep -q "folded walls repaired in [1-9][0-9]* regions" cycle.log || fail "no folded wall repaired"
    run 2 remesh-check -i next.pvtu >/dev/null || fail "the repaired mesh is not valid"
    python3 - cycle.json <<'EOF2' || fail "the fold's figures"
import json, sys
stages = json.load(open(sys.argv[1]))["stages"]
assert stages["mark"]["folded_walls"] > 0, stages["mark"]["folded_walls"]
fill = stages["fill"]
assert fill["wall_unfolded_patches"] >= 1 and fill["wall_max_distance"] == 0, (fill["wall_unfolded_patches"], fill["wall_max_distance"])
EOF2
    # The same pitch with the volume following (--decay) and the plane sliding: no fold at all.
    run 2 remesh-move -i wing.pvtu -o slid.pvtu --patch 2 --rotate 3 0 1 0 --about 0.25 0 0 --decay 0.5 --slide 3 |
      tee move.log
    grep -q ", 0 held on other walls" move.log || fail "a node of the far field or the plane held: $(cat move.log)"
    run 2 remesh-mark -i slid.pvtu -o marked.pvtu --motion | tee mark.log
    if grep -q "folded by the motion" mark.log; then fail "a sliding plane folded"; fi
    # The STEP of ../shared/cad cut at its symmetry plane, as a half model: unmoved, the raw
    # STEP matches the aircraft at its unit (the plane, through the origin, says nothing of the
    # unit); pitched, the aircraft is no longer where its CAD is (a one-line error with the
    # CAD, a repaired fold of the plane without it).
    cad=$data/../../shared/cad/wing_fuselage.step
    gmsh -3 -format msh22 -nt 1 -setnumber half 1 "$data/wing-fuselage.geo" -o half.msh >gmsh.log 2>&1 ||
      { tail -3 gmsh.log; fail "gmsh half"; }
    run 2 remesh-split -i half.msh -o half.pvtu >/dev/null
    run 2 remesh-cycle -i half.pvtu -o half-next.pvtu --size-spec "$data/wing-fuselage-size.json" --remesh-walls \
      --geometry "$cad" | tee half.log
    grep -q "wing_fuselage.step: scale 0.001 (found), patches by their walls: 1 -> own triangles.*; 2 -> [0-9]* faces.*; 3 -> own triangles" half.log ||
      fail "the half model's match: $(grep wing_fuselage half.log)"
    run 2 remesh-move -i half.pvtu -o half-pitched.pvtu --patch 2 --rotate 3 0 1 0 --about 0.1 0 0 >/dev/null
    expect_error "wing_fuselage.step: no wall of the mesh lies on its faces (at any usual unit scale)" 2 remesh-cycle \
      -i half-pitched.pvtu -o result.pvtu --remesh-walls --geometry "$cad"
    run 2 remesh-cycle -i half-pitched.pvtu -o half-repaired.pvtu | tee half-fold.log
    grep -q "folded walls repaired in [1-9][0-9]* regions" half-fold.log || fail "the half model's fold not repaired"
    run 2 remesh-check -i half-repaired.pvtu >/dev/null || fail "the repaired half model is not valid"
    ;;
  help-version)
    for tool in remesh-split remesh-check remesh-mark remesh-move remesh-colour remesh-repartition remesh-fill remesh-merge remesh-balance remesh-cycle remesh-export; do
      "$tools/$tool" --help | grep -q -- "--input" || fail "$tool --help"
      "$tools/$tool" --version | grep -q "^$tool [0-9]" || fail "$tool --version"
    done
    ;;
  usage)
    for tool in remesh-split remesh-check remesh-mark remesh-move remesh-colour remesh-repartition remesh-fill remesh-merge remesh-balance remesh-cycle remesh-export; do
      status=0
      "$tools/$tool" >/dev/null 2>&1 || status=$?
      [ "$status" -eq 2 ] || fail "$tool without arguments exits $status, expected 2"
    done
    split_store 1 u
    expect_error "overwrite the input" 1 remesh-split -i u.pvtu -o u.pvtu
    ;;
  no-openmpi)
    found=0
    for exe in "$tools"/remesh-*; do
      [ -x "$exe" ] || continue
      found=$((found + 1))
      if ldd "$exe" | grep -qiE 'openmpi|libmpi\.so\.40'; then fail "$exe links OpenMPI"; fi
      ldd "$exe" | grep -q 'libmpich' || fail "$exe does not link MPICH"
    done
    [ "$found" -ge 2 ] || fail "no tools found in $tools"
    ;;
  cgns)
    # CGNS made by CGNS's own converters, not by us: TetGen's mesh of a box around a cavity
    # through tetgen_to_cgns (a TRI_3 section per face marker) and the same mesh as an ASCII
    # AFLR3 .ugrid through aflr3_to_cgns (BC_t ranges over the faces). Each splits valid with
    # the converters' patch names; remesh-export's file passes cgnscheck, cgns_to_vtk reads it
    # with every node and tet, so does VTK's CGNS reader with each patch under its name, and it
    # splits again with the same names. A zone with a prism is refused by name.
    cat >box.smesh <<'EOF2'
16 3 0 0
1 0 0 0
2 2 0 0
3 2 1 0
4 0 1 0
5 0 0 1
6 2 0 1
7 2 1 1
8 0 1 1
9 0.8 0.4 0.4
10 1.2 0.4 0.4
11 1.2 0.6 0.4
12 0.8 0.6 0.4
13 0.8 0.4 0.6
14 1.2 0.4 0.6
15 1.2 0.6 0.6
16 0.8 0.6 0.6
12 1
4 1 2 3 4 1
4 5 6 7 8 1
4 1 2 6 5 2
4 4 3 7 8 2
4 1 4 8 5 3
4 2 3 7 6 4
4 9 10 11 12 5
4 13 14 15 16 5
4 9 10 14 13 5
4 12 11 15 16 5
4 9 12 16 13 5
4 10 11 15 14 5
1
1 1 0.5 0.5
0
EOF2
    tetgen -pq1.4a0.002 box.smesh >tetgen.log 2>&1 || { tail -3 tetgen.log; fail "tetgen"; }
    tetgen_to_cgns box.1 tetgen.cgns >convert.log 2>&1 || { tail -3 convert.log; fail "tetgen_to_cgns"; }
    run 2 remesh-split -i tetgen.cgns -o tetgen.pvtu | tee split.log
    grep -q "0 inverted, patches 1=Tri Group 1 2=Tri Group 2 3=Tri Group 3 4=Tri Group 4 5=Tri Group 5$" split.log ||
      fail "tetgen_to_cgns's patches"
    run 2 remesh-check -i tetgen.pvtu >check.log || { cat check.log; fail "TetGen's CGNS mesh is not valid"; }
    python3 - box.1 box.ugrid mixed.ugrid <<'EOF2'
import sys
stem, out, mixed = sys.argv[1:]
def rows(path):
    lines = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return lines[1:]
nodes, faces, tets = rows(stem + ".node"), rows(stem + ".face"), rows(stem + ".ele")
def write(path, prism):
    extra = [["3", "0", "0"], ["4", "0", "0"], ["3", "1", "0"], ["3", "0", "1"], ["4", "0", "1"], ["3", "1", "1"]] if prism else []
    n = len(nodes)
    tris = [t[1:4] for t in faces] + ([[str(n + 1), str(n + 2), str(n + 3)], [str(n + 4), str(n + 5), str(n + 6)]] if prism else [])
    tags = [t[4] for t in faces] + (["9", "9"] if prism else [])
    quads = [[n + 1, n + 2, n + 5, n + 4], [n + 2, n + 3, n + 6, n + 5], [n + 3, n + 1, n + 4, n + 6]] if prism else []
    with open(path, "w") as f:
        f.write(f"{n + len(extra)} {len(tris)} {len(quads)} {len(tets)} 0 {1 if prism else 0} 0\n")
        for p in nodes: f.write(" ".join(p[1:4]) + "\n")
        for p in extra: f.write(" ".join(p) + "\n")
        for t in tris: f.write(" ".join(t) + "\n")
        for q in quads: f.write(" ".join(map(str, q)) + "\n")
        for t in tags: f.write(t + "\n")
        for q in quads: f.write("9\n")
        for t in tets: f.write(" ".join(t[1:5]) + "\n")
        if prism: f.write(" ".join(str(n + k) for k in range(1, 7)) + "\n")
write(out, False)
write(mixed, True)
EOF2
    aflr3_to_cgns -f box.ugrid aflr.cgns >convert.log 2>&1 || { tail -3 convert.log; fail "aflr3_to_cgns"; }
    run 3 remesh-split -i aflr.cgns -o aflr.pvtu | tee split.log
    names="patches 1=UserDefined 1 2=UserDefined 2 3=UserDefined 3 4=UserDefined 4 5=UserDefined 5"
    grep -q "$names$" split.log || fail "aflr3_to_cgns's BC names"
    run 3 remesh-check -i aflr.pvtu >check.log || { cat check.log; fail "AFLR3's CGNS mesh is not valid"; }
    run 3 remesh-export -i aflr.pvtu -o out.cgns --stats export.json | tail -1
    cgnscheck out.cgns >cgnscheck.log 2>&1 || { tail -5 cgnscheck.log; fail "cgnscheck"; }
    grep -q "checking complete" cgnscheck.log && ! grep -q "ERROR\|WARNING" cgnscheck.log || { cat cgnscheck.log; fail "cgnscheck"; }
    mkdir vtk && cgns_to_vtk out.cgns vtk >convert.log 2>&1 || { tail -3 convert.log; fail "cgns_to_vtk"; }
    expected=$(sed -n 's/^remesh-check: \([0-9]*\) nodes, \([0-9]*\) tets.*/POINTS \1 CELLS \2/p' check.log)
    found=$(python3 -c "import re,sys; d=open('vtk/Zone.vtk','rb').read(); print('POINTS', re.search(rb'POINTS (\d+)', d).group(1).decode(), 'CELLS', re.search(rb'CELLS (\d+)', d).group(1).decode())")
    [ "$found" = "$expected" ] || fail "cgns_to_vtk found $found, the mesh has $expected"
    # VTK's own CGNS reader (ParaView's), in a separate system python: every node and tet in
    # the volume, each patch a block of triangles under its name, the triangles all there.
    /usr/bin/python3 "$tests/vtk_cgns.py" out.cgns >vtk.log 2>&1 || { tail -3 vtk.log; fail "VTK's CGNS reader"; }
    set -- $(sed -n 's/^remesh-check: \([0-9]*\) nodes, \([0-9]*\) tets, \([0-9]*\) boundary.*/\1 \2 \3/p' check.log)
    nodes=$1 tets=$2 triangles=$3
    grep -qx "volume $nodes nodes tets $tets" vtk.log || { cat vtk.log; fail "VTK's CGNS reader: not $nodes nodes, $tets tets"; }
    [ "$(sed -n 's/^patch \(.*\) triangles [0-9]*$/\1/p' vtk.log | tr '\n' ,)" = "UserDefined 1,UserDefined 2,UserDefined 3,UserDefined 4,UserDefined 5," ] ||
      { cat vtk.log; fail "VTK's CGNS reader: other patch names"; }
    [ "$(awk '$1 == "patch" { n += $NF } END { print n }' vtk.log)" = "$triangles" ] ||
      { cat vtk.log; fail "VTK's CGNS reader: not $triangles triangles"; }
    ! grep -q "^other" vtk.log || { cat vtk.log; fail "VTK's CGNS reader: blocks we did not write"; }
    run 2 remesh-split -i out.cgns -o back.pvtu | tee split.log
    grep -q "$names$" split.log || fail "the patch names did not survive the round trip"
    aflr3_to_cgns -f mixed.ugrid mixed.cgns >convert.log 2>&1 || { tail -3 convert.log; fail "aflr3_to_cgns"; }
    expect_error "holds .*PENTA_6.*: only TETRA_4 cells and TRI_3 boundary faces are read" 2 remesh-split -i mixed.cgns -o result.pvtu
    ;;
  meshio)
    # A serial .vtu written by meshio (Debian's python3-meshio, in the system python): its
    # default (inline base64, zlib, no header_type, Int64 cell types, the patch as
    # gmsh:physical), uncompressed and ASCII. Each splits into the mesh the .msh splits into:
    # remesh-check's line (counts and quality figures) the same, less the patch names meshio
    # does not write.
    run 3 remesh-split -i "$data/store.msh" -o msh.pvtu >/dev/null
    run 3 remesh-check -i msh.pvtu >check.log || { cat check.log; fail "the .msh's mesh is not valid"; }
    figures() { sed -n 's/^remesh-check: \([0-9].*\)/\1/p' check.log | sed 's/, patches .*//'; }
    expected=$(figures)
    for kind in zlib none ascii; do
      /usr/bin/python3 -c "
import sys, meshio
mesh = meshio.read(sys.argv[1])
if sys.argv[3] == 'ascii':
    mesh.write(sys.argv[2], binary=False)
else:
    mesh.write(sys.argv[2], compression=None if sys.argv[3] == 'none' else 'zlib')" "$data/store.msh" "$kind.vtu" "$kind" ||
        fail "meshio could not write $kind.vtu"
      run 3 remesh-split -i "$kind.vtu" -o "$kind.pvtu" >/dev/null
      run 3 remesh-check -i "$kind.pvtu" >check.log || { cat check.log; fail "meshio's $kind .vtu is not valid"; }
      [ "$(figures)" = "$expected" ] ||
        { cat check.log; fail "meshio's $kind .vtu is not the mesh of the .msh: $expected"; }
    done
    ;;
  *)
    fail "unknown case"
    ;;
esac
echo "ok ($case_name)"
