# Unit and physics tests: every tests/test_*.cpp goes into one GoogleTest binary.
# dem tests link only bg_dem (no deal.II); app tests run the app binaries.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(bg_tests ${TEST_SOURCES})
target_link_libraries(bg_tests PRIVATE bg_coupling bg_dem GTest::gtest GTest::gtest_main)
target_compile_definitions(bg_tests PRIVATE
  BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BG_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bg_tests prepare_sample calibrate_grid coupled_pullout compare_runs diagnose make_recording)
include(GoogleTest)
gtest_discover_tests(bg_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# FE tests: a second binary (deal.II, its own main).
file(GLOB FEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fem/*.cpp)
add_executable(bg_fem_tests ${FEM_TEST_SOURCES})
target_link_libraries(bg_fem_tests bg_coupling bg_fem bg_dem GTest::gtest)
target_compile_definitions(bg_fem_tests PRIVATE
  BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BG_BINARY_DIR="${CMAKE_BINARY_DIR}")
DEAL_II_SETUP_TARGET(bg_fem_tests)
gtest_discover_tests(bg_fem_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# Diagnosis tests: a third binary (deal.II, for the FE calibration tests it simulates).
file(GLOB DIAGNOSIS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/diagnosis/*.cpp)
add_executable(bg_diagnosis_tests ${DIAGNOSIS_TEST_SOURCES})
target_link_libraries(bg_diagnosis_tests bg_synthetic bg_diagnosis bg_fem GTest::gtest)
target_compile_definitions(bg_diagnosis_tests PRIVATE
  BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BG_BINARY_DIR="${CMAKE_BINARY_DIR}")
DEAL_II_SETUP_TARGET(bg_diagnosis_tests)
gtest_discover_tests(bg_diagnosis_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
