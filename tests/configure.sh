#!/bin/sh
# The configure line of the README's "Elsewhere" install, with this machine's paths: every
# dependency named by a CMake variable, the MPI wrappers by name (as a cluster's modules give
# them), into a fresh build folder. Only configures: the build itself is the suite's.
#   sh tests/configure.sh SOURCE_DIR PTSCOTCH_ROOT
set -eu
source=$1 scotch=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/remesh-configure.XXXXXX")
trap 'rm -rf "$work"' EXIT
cmake -S "$source" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DMPI_CXX_COMPILER=mpicxx.mpich -DMPI_C_COMPILER=mpicc.mpich -DMPIEXEC_EXECUTABLE="$(command -v mpiexec.mpich)" \
  -DPTSCOTCH_ROOT="$scotch" -DGMSH_ROOT=/usr -DCMAKE_INSTALL_PREFIX="$work/prefix" >"$work/configure.log" 2>&1 ||
  { tail -20 "$work/configure.log"; echo "FAIL (configure): the README's configure line does not configure" >&2; exit 1; }
grep -q "^MPI_CXX_COMPILER:FILEPATH=.*/mpicxx.mpich$" "$work/build/CMakeCache.txt" ||
  { grep MPI_CXX_COMPILER "$work/build/CMakeCache.txt"; echo "FAIL (configure): MPI_CXX_COMPILER not as given" >&2; exit 1; }
echo "configure: the README's configure line works with every dependency named"
