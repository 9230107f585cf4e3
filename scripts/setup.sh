#!/usr/bin/env bash
# Installs everything the project needs on Debian 12 (bookworm), as root, idempotently:
# Debian packages, then PT-Scotch 7.0.3 built against MPICH from Debian's source package.
# Debian's binary libptscotch links OpenMPI, which must never share a process with MPICH.
#
#   scripts/setup.sh            # prints the PT-Scotch prefix it used on the last line
#   SCOTCH_PREFIX=/opt/x scripts/setup.sh
set -euo pipefail

SCOTCH_PREFIX=${SCOTCH_PREFIX:-/opt/ptscotch-mpich}
SCOTCH_VERSION=7.0.3
PACKAGES=(
  build-essential cmake ccache pkg-config dpkg-dev
  mpich libmpich-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libvtk9-dev
  libcli11-dev catch2 nlohmann-json3-dev
  gmsh libgmsh-dev
  libcgns-dev libhdf5-dev cgns-convert  # CGNS in and out; cgns-convert: CGNS's own converters, for the tests
  flex bison zlib1g-dev
  python3 python3-vtk9  # python3-vtk9: VTK's own CGNS reader, a cross-check from the tests (never in our processes)
  python3-meshio  # the tests' serial .vtu files from a writer that is not VTK's
  tetgen  # scripts/tetgen-mesh: bench/robust's meshes from another generator
)

log() { echo "setup: $*" >&2; }

need_root() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: $1: run scripts/setup.sh as root once" >&2
    exit 1
  fi
}

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  need_root "packages missing: ${missing[*]}"
  log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# VTK pulls OpenMPI in and may make it the default mpicc/mpiexec; the build never relies on
# the defaults (it names the .mpich binaries), but a user's shell would: point them at MPICH.
[ "$(id -u)" -eq 0 ] && for alt in mpi mpirun; do
  target=$(update-alternatives --list "$alt" 2>/dev/null | grep -m1 mpich || true)
  [ -n "$target" ] && update-alternatives --set "$alt" "$target" >/dev/null 2>&1 || true
done

if [ -f "$SCOTCH_PREFIX/lib/libptscotch.a" ] && [ -f "$SCOTCH_PREFIX/include/ptscotch.h" ] \
   && grep -q "SCOTCH_VERSION $SCOTCH_VERSION" "$SCOTCH_PREFIX/.built-version" 2>/dev/null; then
  log "PT-Scotch $SCOTCH_VERSION (MPICH) already in $SCOTCH_PREFIX"
  echo "$SCOTCH_PREFIX"
  exit 0
fi

need_root "PT-Scotch $SCOTCH_VERSION (MPICH) is not built in $SCOTCH_PREFIX"
src_list=/etc/apt/sources.list.d/remesh-deb-src.sources
if ! grep -rqs '^Types:.*deb-src' /etc/apt/sources.list.d/ && ! grep -qs '^deb-src' /etc/apt/sources.list; then
  log "enabling deb-src for bookworm"
  cat > "$src_list" <<SRC
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  apt-get update -q
fi

work=$(mktemp -d /tmp/ptscotch-build.XXXXXX)
trap 'rm -rf "$work"' EXIT
log "building PT-Scotch $SCOTCH_VERSION against MPICH in $work"
(
  cd "$work"
  apt-get source -q --download-only scotch >/dev/null
  dpkg-source -x --skip-patches scotch_*.dsc src >/dev/null
  # Static, position-independent libraries: Debian's shared libptscotch carries no RUNPATH to
  # reach libscotch, so a tool's own RPATH would not be enough.
  cmake -S src -B build -DCMAKE_BUILD_TYPE=Release \
    -DMPI_C_COMPILER=mpicc.mpich -DMPI_Fortran_COMPILER=mpif90.mpich \
    -DBUILD_LIBESMUMPS=OFF -DBUILD_LIBSCOTCHMETIS=OFF -DINSTALL_METIS_HEADERS=OFF \
    -DBUILD_SHARED_LIBS=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DBUILD_PTSCOTCH=ON \
    -DCMAKE_INSTALL_PREFIX="$SCOTCH_PREFIX" >build.log 2>&1 || { tail -40 build.log >&2; exit 1; }
  cmake --build build -j"$(nproc)" >>build.log 2>&1 || { tail -40 build.log >&2; exit 1; }
  cmake --install build >>build.log 2>&1 || { tail -40 build.log >&2; exit 1; }
)
grep -m1 -q . "$SCOTCH_PREFIX/include/ptscotch.h"
echo "SCOTCH_VERSION $SCOTCH_VERSION mpich" > "$SCOTCH_PREFIX/.built-version"
log "PT-Scotch installed in $SCOTCH_PREFIX"
echo "$SCOTCH_PREFIX"
