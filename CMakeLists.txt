cmake_minimum_required(VERSION 3.22)
project(tandemtune VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Offline gain scheduling for two quadrotors carrying one beam")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TANDEMTUNE_BUILD_TESTS "Build the GoogleTest suites" ON)

# One place for the project's warning flags; every target links it.
add_library(tandemtune_warnings INTERFACE)
target_compile_options(tandemtune_warnings INTERFACE -Wall -Wextra -Wpedantic)

include(cmake/Dependencies.cmake)

add_subdirectory(lib)
add_subdirectory(optimize)
add_subdirectory(fit)
add_subdirectory(apps)

if(TANDEMTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
