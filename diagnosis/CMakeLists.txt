# diagnosis/: the mismatch diagnosis. The core (recording, residual_analysis,
# least_squares_fit, diagnosis) is plain C++ + Eigen; the scenarios bring the models
# (calibration_scenario: fem/). synthetic/ is the generator of concealed-effect
# recordings, linked by its app and the tests, never by `diagnose`.
add_library(bg_diagnosis STATIC recording.cpp residual_analysis.cpp least_squares_fit.cpp diagnosis.cpp
            report.cpp calibration_scenario.cpp pullout_scenario.cpp)
target_include_directories(bg_diagnosis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bg_diagnosis bg_fem Eigen3::Eigen Threads::Threads)
target_compile_options(bg_diagnosis PRIVATE -Wall -Wextra)

add_library(bg_synthetic STATIC synthetic/synthetic_recording.cpp synthetic/concealed_effect_set.cpp)
target_include_directories(bg_synthetic PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bg_synthetic bg_diagnosis bg_fem Eigen3::Eigen)
target_compile_options(bg_synthetic PRIVATE -Wall -Wextra)
