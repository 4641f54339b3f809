# libFuzzer targets (CPMSIM_BUILD_FUZZERS=ON, clang; see scripts/fuzz.sh). The library is built
# with -fsanitize=address,undefined and, on the files a scenario's reading reaches, libFuzzer's
# coverage (-fsanitize=fuzzer-no-link: the top-level file), not the tests sharing the tree; the
# fuzzers link libFuzzer's main.
add_executable(scenario_fuzzer scenario_fuzzer.cpp)
target_link_libraries(scenario_fuzzer PRIVATE cpmsim::cpmsim)
target_compile_options(scenario_fuzzer PRIVATE -Wall -Wextra -Wpedantic ${CPMSIM_FUZZ_COVERAGE_FLAGS})
target_link_options(scenario_fuzzer PRIVATE -fsanitize=fuzzer)
