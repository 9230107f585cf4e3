# Finds PT-Scotch built against MPICH (scripts/setup.sh builds it into /opt/ptscotch-mpich).
# Hint: PTSCOTCH_ROOT. Only that prefix is searched, so Debian's sequential or OpenMPI builds
# in /usr are never picked up by accident.
# Defines PTScotch::PTScotch.
set(PTSCOTCH_ROOT "/opt/ptscotch-mpich" CACHE PATH "Prefix of the MPICH build of PT-Scotch")

find_path(PTSCOTCH_INCLUDE_DIR ptscotch.h PATHS ${PTSCOTCH_ROOT}/include NO_DEFAULT_PATH)
find_library(PTSCOTCH_LIBRARY ptscotch PATHS ${PTSCOTCH_ROOT}/lib NO_DEFAULT_PATH)
find_library(PTSCOTCHERR_LIBRARY ptscotcherr PATHS ${PTSCOTCH_ROOT}/lib NO_DEFAULT_PATH)
find_library(SCOTCH_LIBRARY scotch PATHS ${PTSCOTCH_ROOT}/lib NO_DEFAULT_PATH)
find_library(SCOTCHERR_LIBRARY scotcherr PATHS ${PTSCOTCH_ROOT}/lib NO_DEFAULT_PATH)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(PTScotch
  REQUIRED_VARS PTSCOTCH_LIBRARY PTSCOTCHERR_LIBRARY SCOTCH_LIBRARY SCOTCHERR_LIBRARY PTSCOTCH_INCLUDE_DIR
  REASON_FAILURE_MESSAGE "run scripts/setup.sh, or set PTSCOTCH_ROOT to the MPICH build of PT-Scotch")

if(PTScotch_FOUND AND NOT TARGET PTScotch::PTScotch)
  find_package(Threads REQUIRED)
  find_package(ZLIB REQUIRED)
  add_library(PTScotch::PTScotch INTERFACE IMPORTED)
  set_target_properties(PTScotch::PTScotch PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${PTSCOTCH_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES
      "${PTSCOTCH_LIBRARY};${PTSCOTCHERR_LIBRARY};${SCOTCH_LIBRARY};${SCOTCHERR_LIBRARY};ZLIB::ZLIB;Threads::Threads;m;rt")
endif()
mark_as_advanced(PTSCOTCH_INCLUDE_DIR PTSCOTCH_LIBRARY PTSCOTCHERR_LIBRARY SCOTCH_LIBRARY SCOTCHERR_LIBRARY)
