# Builds against an installed tandemtune:
#   cmake -S examples/resumable_table -B build-example -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.22)
project(resumable_table LANGUAGES CXX)
find_package(tandemtune 0.1 REQUIRED)
add_executable(resumable_table main.cpp)
target_link_libraries(resumable_table PRIVATE tandemtune::studies)
