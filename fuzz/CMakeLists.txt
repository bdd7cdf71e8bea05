# libFuzzer targets (clang; configured by OREBREAK_FUZZ, run by tools/fuzz.sh). The readers in the library
# are built with -fsanitize=fuzzer-no-link (src/CMakeLists.txt) so they are coverage-guided; these link
# libFuzzer's main.
foreach(target fuzz_case_config fuzz_csv)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE orebreak_lib)
  target_compile_options(${target} PRIVATE ${OREBREAK_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
