cmake_minimum_required(VERSION 3.20)

# The tools must link MPICH only: VTK's packages make OpenMPI the default mpicc, so name the
# MPICH wrappers before anything looks for MPI, unless the caller names others (a cluster's
# MPI): set() on a cache entry given by -D without a type would turn a name like mpicxx into a
# path below the source folder.
if(NOT DEFINED MPI_C_COMPILER)
  set(MPI_C_COMPILER mpicc.mpich CACHE FILEPATH "MPICH C wrapper")
endif()
if(NOT DEFINED MPI_CXX_COMPILER)
  set(MPI_CXX_COMPILER mpicxx.mpich CACHE FILEPATH "MPICH C++ wrapper")
endif()
if(NOT DEFINED MPIEXEC_EXECUTABLE)
  set(MPIEXEC_EXECUTABLE /usr/bin/mpiexec.mpich CACHE FILEPATH "MPICH launcher")
endif()

project(remesh VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Tools run from the build tree and from an install without LD_LIBRARY_PATH.
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Before any find_package: a package's config (seen with this stack) can otherwise put
# BUILD_TESTING=OFF into a fresh cache first.
include(CTest)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)

find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Threads REQUIRED)
find_package(PTScotch REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOXMLParser)
find_package(CGAL 5.5 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Gmsh REQUIRED)
find_package(CGNS REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# GCC 12 reports false maybe-uninitialized warnings inside std::variant (GCC bug 105562) and
# false restrict warnings on string concatenation (GCC bug 105329).
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-maybe-uninitialized -Wno-restrict)

add_subdirectory(libremesh)
add_subdirectory(tools)
add_subdirectory(bench)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# cmake --install: the tools, the library with its headers, and the CMake package remesh
# (find_package(remesh); target remesh::remesh), which finds the same dependencies again.
include(CMakePackageConfigHelpers)
set(REMESH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/remesh)
install(EXPORT remeshTargets NAMESPACE remesh:: DESTINATION ${REMESH_CMAKE_DIR})
configure_package_config_file(cmake/remeshConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/remeshConfig.cmake
  INSTALL_DESTINATION ${REMESH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/remeshConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/remeshConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/remeshConfigVersion.cmake
  cmake/FindCGNS.cmake cmake/FindGmsh.cmake cmake/FindPTScotch.cmake DESTINATION ${REMESH_CMAKE_DIR})
