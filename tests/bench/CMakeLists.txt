find_package(benchmark REQUIRED)
add_executable(bench_model model_bench.cpp)
target_link_libraries(bench_model PRIVATE cdpr_test_support benchmark::benchmark)
target_compile_options(bench_model PRIVATE -Wall -Wextra)
# Figures go in the notes, never into assertions: CTest only checks the benchmarks still run.
add_test(NAME bench_model_smoke COMMAND bench_model --benchmark_min_time=0.001)
set_tests_properties(bench_model_smoke PROPERTIES LABELS bench)
