# validation/: long validations, not part of ctest (their short variants are tests).
#   cmake --build build --target validate_diagnosis && ./build/validation/validate_diagnosis
add_executable(validate_diagnosis validate_diagnosis.cpp)
target_link_libraries(validate_diagnosis bg_synthetic bg_diagnosis bg_fem)
target_compile_definitions(validate_diagnosis PRIVATE BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
DEAL_II_SETUP_TARGET(validate_diagnosis)
