# tandemtune::pipeline — what turns the numerical libraries into long, resumable jobs: files read
# with bounds and written atomically (file_io), the checkpoint file and its records (checkpoint,
# records). Its I/O is what those names say and nothing else: it never prints.
add_library(tandemtune_pipeline
  src/file_io.cpp
  src/checkpoint.cpp
  src/records.cpp
)
add_library(tandemtune::pipeline ALIAS tandemtune_pipeline)
set_target_properties(tandemtune_pipeline PROPERTIES EXPORT_NAME pipeline)
target_include_directories(tandemtune_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tandemtune_pipeline
  PUBLIC tandemtune::core tandemtune::optimize
  PRIVATE tandemtune_warnings)
# Consumers of the installed package compile with the standard the headers need.
target_compile_features(tandemtune_pipeline PUBLIC cxx_std_20)
