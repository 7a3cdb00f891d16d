# libFuzzer harnesses of the readers. Configured only with -DTANDEMTUNE_FUZZ=ON and
# clang (scripts/sanitize.sh does both, with TANDEMTUNE_SANITIZE beside it); every library is then
# built with ASan and UBSan, and the harnesses and the readers they drive (tandemtune_fuzzed_sources,
# the top-level CMakeLists.txt) with libFuzzer's coverage as well.
foreach(harness scenario table model checkpoint calibrate_target frontend ulog)
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE tandemtune::core tandemtune::fit)
  target_compile_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_checkpoint PRIVATE tandemtune::studies)
target_link_libraries(fuzz_table PRIVATE tandemtune::studies)
target_link_libraries(fuzz_calibrate_target PRIVATE tandemtune::studies)
target_link_libraries(fuzz_ulog PRIVATE tandemtune::engine)
