find_package(benchmark REQUIRED)
add_executable(cpmsim_bench batch_bench.cpp)
target_link_libraries(cpmsim_bench PRIVATE cpmsim::cpmsim benchmark::benchmark)
