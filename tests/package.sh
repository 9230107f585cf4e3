#!/bin/sh
# cmake --install into a fresh prefix, then a program outside the project found with
# find_package(remesh) is built against it and reads the demo mesh on 2 ranks; the installed
# tools run from the prefix.
#   sh tests/package.sh BUILD_DIR SOURCE_DIR MPIEXEC
set -eu
build=$1 source=$2 mpiexec=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/remesh-package.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL (package): $*" >&2; exit 1; }
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" || { cat "$work/install.log"; fail "install"; }
for tool in split check move mark colour repartition fill merge balance cycle export; do
  [ -x "$work/prefix/bin/remesh-$tool" ] || fail "bin/remesh-$tool not installed"
done
"$work/prefix/bin/remesh-cycle" --version | grep -q "remesh-cycle" || fail "the installed remesh-cycle does not run"
[ -f "$work/prefix/include/remesh/vtu_read.hpp" ] || fail "headers not installed"
cmake -S "$source/tests/package" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "find_package(remesh)"; }
cmake --build "$work/consumer" >"$work/build.log" 2>&1 || { tail -30 "$work/build.log"; fail "building against the package"; }
tets=$("$mpiexec" -n 2 "$work/consumer/count-tets" "$source/data/store.msh")
[ "$tets" = 53286 ] || fail "the consumer read $tets tets of store.msh, not 53286"
echo "package: installed, found by find_package(remesh), a consumer read $tets tets on 2 ranks"
