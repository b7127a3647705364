# validation/: long validations, not part of ctest (their short variants are tests).
#   cmake --build build --target validate_diagnosis coupled_pullout && ./build/validation/validate_diagnosis [--pullout]
add_executable(validate_diagnosis validate_diagnosis.cpp)
target_link_libraries(validate_diagnosis bg_synthetic bg_diagnosis bg_fem)
target_compile_definitions(validate_diagnosis PRIVATE BG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           BG_BINARY_DIR="${CMAKE_BINARY_DIR}")
DEAL_II_SETUP_TARGET(validate_diagnosis)
