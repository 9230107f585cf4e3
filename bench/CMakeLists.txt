foreach(bench cad io mark repartition)
  add_executable(remesh-bench-${bench} drivers/${bench}.cpp)
  target_link_libraries(remesh-bench-${bench} PRIVATE remesh CLI11::CLI11)
endforeach()
