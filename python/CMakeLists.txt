# The Python module `tandemtune` (docs/python.md): the package's Python half copied beside the C++
# half, so that the build tree's python/ folder is importable (PYTHONPATH=build/python), and both
# installed into TANDEMTUNE_PYTHON_INSTALL_DIR under the prefix.
pybind11_add_module(tandemtune_python module.cpp)
target_link_libraries(tandemtune_python PRIVATE tandemtune::studies tandemtune_warnings
                      OpenMP::OpenMP_CXX)
# The plotting scripts of the source tree, found when the package is used from the build tree.
target_compile_definitions(tandemtune_python PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(_package_dir ${PROJECT_BINARY_DIR}/python/tandemtune)
set_target_properties(tandemtune_python PROPERTIES OUTPUT_NAME _tandemtune
                      LIBRARY_OUTPUT_DIRECTORY ${_package_dir})
configure_file(tandemtune/__init__.py ${_package_dir}/__init__.py COPYONLY)

set(TANDEMTUNE_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where under the prefix `cmake --install` puts the Python package")
install(TARGETS tandemtune_python LIBRARY DESTINATION ${TANDEMTUNE_PYTHON_INSTALL_DIR}/tandemtune
        COMPONENT python)
install(FILES tandemtune/__init__.py DESTINATION ${TANDEMTUNE_PYTHON_INSTALL_DIR}/tandemtune
        COMPONENT python)

# pytest suites (Debian's python3-pytest), one CTest test per file; each compares with the CLI.
if(TANDEMTUNE_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE _no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_no_pytest)
    message(FATAL_ERROR "tandemtune: the Python tests need pytest and numpy for ${Python_EXECUTABLE}; "
                        "install the Debian packages 'python3-pytest python3-numpy' "
                        "(scripts/install-deps.sh installs every dependency)")
  endif()
  file(GLOB _python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(_file IN LISTS _python_tests)
    get_filename_component(_name ${_file} NAME_WE)
    add_test(NAME python.${_name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${_file})
    # COST: each file is one process of several seconds (up to half a minute), started among the
    # first so that it does not run alone at the end.
    set_tests_properties(python.${_name} PROPERTIES LABELS python COST 20 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;TANDEMTUNE_CLI=$<TARGET_FILE:tandemtune>;TANDEMTUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TANDEMTUNE_BUILD_DIR=${PROJECT_BINARY_DIR}")
  endforeach()
endif()
