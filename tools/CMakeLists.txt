foreach(tool split check mark move colour repartition fill merge balance cycle)
  add_executable(remesh-${tool} ${tool}.cpp)
  target_link_libraries(remesh-${tool} PRIVATE remesh CLI11::CLI11)
endforeach()
