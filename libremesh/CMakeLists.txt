add_library(remesh STATIC
  adjacency.cpp
  balance.cpp
  cad_match.cpp
  cgns.cpp
  check.cpp
  colour.cpp
  contract.cpp
  cores.cpp
  cycle.cpp
  comm.cpp
  field.cpp
  fill.cpp
  fill_cgal.cpp
  fill_gmsh.cpp
  fill_repair.cpp
  geometry.cpp
  global_ids.cpp
  halo.cpp
  hole.cpp
  import.cpp
  interpolate.cpp
  intersect.cpp
  vtu_layout.cpp
  vtu_read.cpp
  vtu_stream.cpp
  vtu_write.cpp
  locate.cpp
  merge.cpp
  mesh.cpp
  migrate.cpp
  move.cpp
  msh.cpp
  pair_tests.cpp
  partition.cpp
  plane_triangulation.cpp
  predicates.cpp
  quality.cpp
  region_report.cpp
  remesh_regions.cpp
  repartition.cpp
  sizing.cpp
  split.cpp
  stages.cpp
  json.cpp
  mark.cpp
  stopwatch.cpp
  surface_distance.cpp
  tool.cpp
  walls.cpp
  topology.cpp
)
target_include_directories(remesh PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/remesh>)
target_compile_definitions(remesh PUBLIC REMESH_VERSION="${PROJECT_VERSION}")
target_link_libraries(remesh
  PUBLIC MPI::MPI_CXX Threads::Threads
  PRIVATE PTScotch::PTScotch Gmsh::Gmsh CGNS::CGNS CGAL::CGAL CLI11::CLI11 nlohmann_json::nlohmann_json
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOXMLParser ZLIB::ZLIB)
vtk_module_autoinit(TARGETS remesh MODULES VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

install(TARGETS remesh EXPORT remeshTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB remesh_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
install(FILES ${remesh_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/remesh)
