# One Catch2 runner for the library, launched under MPICH at 1, 2 and 3 ranks (the [Parallel]
# cases at 2 and 3); tool-level cases chain the real executables (tools.sh).
set(MPIEXEC ${MPIEXEC_EXECUTABLE})

add_executable(remesh-tests
  main.cpp support.cpp
  adjacency.cpp balance.cpp cgns.cpp check.cpp colour.cpp comm.cpp contract.cpp cores.cpp field.cpp global_ids.cpp halo.cpp intersect.cpp json.cpp mark.cpp mesh.cpp migrate.cpp move.cpp msh.cpp
  partition.cpp predicates.cpp quality.cpp repartition.cpp sizing.cpp split.cpp
  fill.cpp fill_cgal.cpp fill_gmsh.cpp fill_repair.cpp hole.cpp import.cpp interpolate.cpp locate.cpp merge.cpp region_report.cpp remesh_regions.cpp
  surface_distance.cpp topology.cpp union_find.cpp cycle.cpp tool.cpp vtu_layout.cpp vtu_read.cpp vtu_stream.cpp vtu_write.cpp walls.cpp cad_match.cpp geometry.cpp plane_triangulation.cpp stopwatch.cpp pair_tests.cpp)
target_link_libraries(remesh-tests PRIVATE remesh nlohmann_json::nlohmann_json)
target_include_directories(remesh-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# ../shared/cad: public STEP files made elsewhere (CI has shared/ beside the clone)
target_compile_definitions(remesh-tests PRIVATE REMESH_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  REMESH_SHARED_CAD_DIR="${PROJECT_SOURCE_DIR}/../shared/cad")
# vtkType.h for the tests' arrays; VTK's XML writer for serial .vtu files in every encoding
target_link_libraries(remesh-tests PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
# cgnslib.h, for the tests' CGNS files written by the library itself
target_link_libraries(remesh-tests PRIVATE CGNS::CGNS)

add_test(NAME unit-1 COMMAND ${MPIEXEC} -n 1 $<TARGET_FILE:remesh-tests>)
foreach(ranks 2 3)
  add_test(NAME parallel-${ranks} COMMAND ${MPIEXEC} -n ${ranks} $<TARGET_FILE:remesh-tests> "[Parallel]")
endforeach()

set(TOOLS_SH ${CMAKE_CURRENT_SOURCE_DIR}/tools.sh)
set(TOOL_DIR $<TARGET_FILE_DIR:remesh-split>)
set(TOOL_CASES
  split-check-1 split-check-2 split-check-3 same-content redistribute empty-rank
  missing-piece piece-outside truncated no-point-ids bad-connectivity non-finite cell-type
  shared-node-differs duplicate-cell-ids piece-count mark-run mark-bad-spec mark-negative-size
  mark-no-displacement move-mark-motion colour-run repartition-run fill-merge-1 fill-merge-2 fill-merge-3 fill-cgal fill-fails
  other-geometry scattered-quality pipelines cycle walls cad-step cad-iges cad-junction fold cgns meshio
  balance-run help-version usage no-openmpi)
foreach(case ${TOOL_CASES})
  add_test(NAME tool-${case} COMMAND sh ${TOOLS_SH} ${case})
  set_tests_properties(tool-${case} PROPERTIES TIMEOUT 120
    ENVIRONMENT "REMESH_TOOLS=${TOOL_DIR};REMESH_DATA=${PROJECT_SOURCE_DIR}/data;MPIEXEC=${MPIEXEC}")
endforeach()
# unit-1 runs every case on one rank, beside parallel-3 under ctest -j2: its slowest cases fill
# holes under quality limits no fill meets, every attempt mended, and need the longer limit.
set_tests_properties(unit-1 PROPERTIES TIMEOUT 600)
set_tests_properties(parallel-2 parallel-3 PROPERTIES TIMEOUT 300)
add_test(NAME package COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${MPIEXEC})
set_tests_properties(package PROPERTIES TIMEOUT 300)
add_test(NAME configure COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/configure.sh ${PROJECT_SOURCE_DIR} ${PTSCOTCH_ROOT})
set_tests_properties(configure PROPERTIES TIMEOUT 300)
# The README's options table against the tools' --help.
add_test(NAME readme-options COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/readme-options --tools ${TOOL_DIR}
  --check ${PROJECT_SOURCE_DIR}/README.md)
# Damaged inputs against the error contract: 200 seeded cases here; more with
#   python3 tests/fuzz.py --tools build/tools --data data --seed S --count N
add_test(NAME fuzz COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz.py --tools ${TOOL_DIR}
  --data ${PROJECT_SOURCE_DIR}/data --mpiexec ${MPIEXEC} --count 200)
set_tests_properties(fuzz PROPERTIES TIMEOUT 900)
