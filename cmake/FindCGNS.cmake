# Finds the CGNS mid-level library (Debian libcgns-dev, built on the serial HDF5; elsewhere the
# prefixes in CGNS_ROOT and HDF5_ROOT) and that serial HDF5, which cgns.cpp calls once to keep
# HDF5's exit handler from printing after a damaged file. Defines CGNS::CGNS. The MPI builds
# of HDF5 (Debian's link OpenMPI) are never taken.
find_path(CGNS_INCLUDE_DIR cgnslib.h HINTS ${CGNS_ROOT}/include)
find_library(CGNS_LIBRARY cgns HINTS ${CGNS_ROOT}/lib)
find_path(CGNS_HDF5_INCLUDE_DIR hdf5.h HINTS ${HDF5_ROOT}/include PATH_SUFFIXES hdf5/serial)
find_library(CGNS_HDF5_LIBRARY NAMES hdf5_serial hdf5 HINTS ${HDF5_ROOT}/lib)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CGNS REQUIRED_VARS CGNS_LIBRARY CGNS_INCLUDE_DIR CGNS_HDF5_LIBRARY CGNS_HDF5_INCLUDE_DIR)
if(CGNS_FOUND AND NOT TARGET CGNS::CGNS)
  add_library(CGNS::CGNS UNKNOWN IMPORTED)
  set_target_properties(CGNS::CGNS PROPERTIES
    IMPORTED_LOCATION "${CGNS_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CGNS_INCLUDE_DIR};${CGNS_HDF5_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${CGNS_HDF5_LIBRARY}")
endif()
mark_as_advanced(CGNS_INCLUDE_DIR CGNS_LIBRARY CGNS_HDF5_INCLUDE_DIR CGNS_HDF5_LIBRARY)
