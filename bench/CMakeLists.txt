# Benchmarks (not tests): bench_dem vs LIGGGHTS, run by bench/run_benchmark.sh.
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE bg_dem)
