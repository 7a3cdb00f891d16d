# A separate project that uses an installed tandemtune through find_package. It sets no C++
# standard of its own: the exported targets carry theirs (cxx_std_20).
cmake_minimum_required(VERSION 3.22)
project(tandemtune_consumer LANGUAGES CXX)
find_package(tandemtune 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tandemtune::core tandemtune::optimize tandemtune::fit)
# The generated header needs nothing: compiled alone as C++11.
add_executable(header_user header_user.cpp)
set_target_properties(header_user PROPERTIES CXX_STANDARD 11)
target_include_directories(header_user PRIVATE ${SCHEDULE_DIR})
