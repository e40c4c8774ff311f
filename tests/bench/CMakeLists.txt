# Google Benchmark executables: figures for the issue notes, never timed assertions in tests.
add_executable(rrf-bench-core bench_core.cpp)
target_link_libraries(rrf-bench-core PRIVATE rrf::core benchmark::benchmark benchmark::benchmark_main)
rrf_set_warnings(rrf-bench-core)
