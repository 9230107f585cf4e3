# A program outside the project built against the installed package (tests/package.sh).
cmake_minimum_required(VERSION 3.20)
project(remesh-consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(remesh REQUIRED)
add_executable(count-tets count_tets.cpp)
target_link_libraries(count-tets PRIVATE remesh::remesh)
