# Finds the Gmsh C++ API (Debian libgmsh-dev; elsewhere the prefix in GMSH_ROOT). Defines Gmsh::Gmsh.
find_path(GMSH_INCLUDE_DIR gmsh.h HINTS ${GMSH_ROOT}/include)
find_library(GMSH_LIBRARY gmsh HINTS ${GMSH_ROOT}/lib)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Gmsh REQUIRED_VARS GMSH_LIBRARY GMSH_INCLUDE_DIR)
if(Gmsh_FOUND AND NOT TARGET Gmsh::Gmsh)
  add_library(Gmsh::Gmsh UNKNOWN IMPORTED)
  set_target_properties(Gmsh::Gmsh PROPERTIES
    IMPORTED_LOCATION "${GMSH_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")
endif()
mark_as_advanced(GMSH_INCLUDE_DIR GMSH_LIBRARY)
