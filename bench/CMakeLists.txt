# Google Benchmark suite (scripts/benchmarks.sh runs it and writes BENCHMARKS.md). MuJoCo's
# mj_step and mj_forward are in the same binary when cpmsim is built with MuJoCo.
find_package(benchmark REQUIRED)
add_executable(cpmsim_bench kernels_bench.cpp batch_bench.cpp study_bench.cpp identify_bench.cpp
                            design_bench.cpp lanes_bench.cpp)
target_link_libraries(cpmsim_bench PRIVATE cpmsim::cpmsim benchmark::benchmark)
target_compile_definitions(cpmsim_bench PRIVATE CPMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" _cpmsim_bench_type)
target_compile_definitions(cpmsim_bench PRIVATE
  "CPMSIM_BENCH_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\""
  "CPMSIM_BENCH_FLAGS=\"${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_cpmsim_bench_type}} ${CPMSIM_HOT_PATH_FLAGS}\"")
# The sweep command's throughput (sweep_bench.cpp) runs the built CLI, and mpirun when the CLI
# has MPI.
if(TARGET cpmsim_cli)
  target_sources(cpmsim_bench PRIVATE sweep_bench.cpp)
  add_dependencies(cpmsim_bench cpmsim_cli)
  target_compile_definitions(cpmsim_bench PRIVATE "CPMSIM_BENCH_CLI=\"$<TARGET_FILE:cpmsim_cli>\"")
  if(CPMSIM_WITH_MPI)
    target_compile_definitions(cpmsim_bench PRIVATE "CPMSIM_BENCH_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\"")
  endif()
endif()
if(CPMSIM_WITH_MUJOCO)
  target_sources(cpmsim_bench PRIVATE mujoco_bench.cpp)
  target_link_libraries(cpmsim_bench PRIVATE mujoco::mujoco)
endif()

# Writes BENCHMARKS.md from a run of cpmsim_bench (scripts/benchmarks.sh).
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
add_executable(benchmarks_md benchmarks_md.cpp)
target_link_libraries(benchmarks_md PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
target_compile_options(benchmarks_md PRIVATE -Wall -Wextra -Wpedantic)

if(CPMSIM_BUILD_TESTS AND TARGET cpmsim_cli)
  add_test(NAME benchmark_tools
           COMMAND bash ${PROJECT_SOURCE_DIR}/test/cli/benchmark_tools_test.sh
                   $<TARGET_FILE:cpmsim_cli> $<TARGET_FILE:benchmarks_md> $<TARGET_FILE:cpmsim_bench>)
  # The benchmark-table tool: checked once, in the Release build (test/CMakeLists.txt's labels).
  set_tests_properties(benchmark_tools PROPERTIES LABELS docs)
endif()
