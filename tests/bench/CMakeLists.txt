# Benchmarks (Google Benchmark) and their shared fixtures. Timing lives here, never in pass/fail
# tests. Build Release: scripts/bench.sh.
find_package(benchmark REQUIRED)

add_library(headtrack_bench_data STATIC bench_data.cc)
target_link_libraries(headtrack_bench_data PUBLIC headtrack::core)


add_executable(headtrack_core_bench core_bench.cc)
target_link_libraries(headtrack_core_bench PRIVATE headtrack_bench_data headtrack::core benchmark::benchmark)
