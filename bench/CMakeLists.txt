add_executable(remesh-bench-io io.cpp)
target_link_libraries(remesh-bench-io PRIVATE remesh CLI11::CLI11)
