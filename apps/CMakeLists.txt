# apps: thin drivers (parse .prm, build, run, write). Only apps/ and fem/ see deal.II.
add_library(bg_prm STATIC common/prm_input.cpp common/curve_compare.cpp)
target_include_directories(bg_prm PUBLIC ${CMAKE_SOURCE_DIR})
DEAL_II_SETUP_TARGET(bg_prm)

add_executable(prepare_sample prepare_sample/prepare_sample.cpp
               prepare_sample/preparation_parameters.cpp common/progress.cpp common/plot.cpp common/preparation_history.cpp)
target_link_libraries(prepare_sample bg_dem bg_prm)
DEAL_II_SETUP_TARGET(prepare_sample)

add_executable(calibrate_grid calibrate_grid/calibrate_grid.cpp common/plot.cpp common/bonded_grid_parameters.cpp)
target_link_libraries(calibrate_grid bg_fem bg_coupling bg_dem bg_prm)
DEAL_II_SETUP_TARGET(calibrate_grid)

add_executable(coupled_pullout coupled_pullout/coupled_pullout.cpp coupled_pullout/pullout_parameters.cpp
               prepare_sample/preparation_parameters.cpp common/progress.cpp common/plot.cpp common/preparation_history.cpp
               common/bonded_grid_parameters.cpp)
target_link_libraries(coupled_pullout bg_coupling bg_fem bg_dem bg_prm)
DEAL_II_SETUP_TARGET(coupled_pullout)

add_executable(compare_runs compare_runs/compare_runs.cpp common/plot.cpp)
target_link_libraries(compare_runs bg_prm bg_dem)
DEAL_II_SETUP_TARGET(compare_runs)

add_executable(diagnose diagnose/diagnose.cpp common/plot.cpp)
target_link_libraries(diagnose bg_diagnosis bg_fem bg_prm)
DEAL_II_SETUP_TARGET(diagnose)

add_executable(make_recording make_recording/make_recording.cpp)
target_link_libraries(make_recording bg_synthetic bg_diagnosis bg_fem bg_prm)
DEAL_II_SETUP_TARGET(make_recording)
