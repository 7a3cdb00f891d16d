# tandemtune_library(<short name> SOURCES ... [PUBLIC ...] [PRIVATE ...])
# One library of the project: target tandemtune_<name>, alias and exported name tandemtune::<name>,
# headers under <folder>/include (installed as include/), the project's warnings, and the C++
# standard its headers need carried to every consumer of the installed package.
function(tandemtune_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target tandemtune_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(tandemtune::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE tandemtune_warnings ${ARG_PRIVATE})
  target_compile_features(${target} PUBLIC cxx_std_20)
endfunction()
