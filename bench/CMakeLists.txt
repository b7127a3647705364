# Benchmarks (not tests): bench_dem vs LIGGGHTS, run by bench/run_benchmark.sh.
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE bg_dem)

# A saved bed cycled to equilibrium (settle_bed): dem/ alone.
add_executable(settle_bed settle_bed.cpp)
target_link_libraries(settle_bed PRIVATE bg_dem)

# The sphere-rib contact layer's cost per DEM step (bench_coupling).
add_executable(bench_coupling bench_coupling.cpp)
target_link_libraries(bench_coupling bg_coupling bg_fem bg_dem)
target_compile_definitions(bench_coupling PRIVATE BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
DEAL_II_SETUP_TARGET(bench_coupling)

# The FE grid's explicit step in the pull-out box (bench_fe_step).
add_executable(bench_fe_step bench_fe_step.cpp)
target_link_libraries(bench_fe_step bg_coupling bg_fem bg_dem)
target_compile_definitions(bench_fe_step PRIVATE BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
DEAL_II_SETUP_TARGET(bench_fe_step)

# The static FE solver on the calibration runs a diagnosis makes (bench_static_solve).
add_executable(bench_static_solve bench_static_solve.cpp)
target_link_libraries(bench_static_solve bg_fem)
target_compile_definitions(bench_static_solve PRIVATE BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
DEAL_II_SETUP_TARGET(bench_static_solve)
