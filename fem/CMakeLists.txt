# fem/: the geogrid as a deal.II beam finite-element model. Knows nothing of particles.
# Only beam_model.cpp includes deal.II; the other files are plain C++ + Eigen.
file(GLOB FEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bg_fem STATIC ${FEM_SOURCES})
target_include_directories(bg_fem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bg_fem Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(bg_fem PRIVATE -Wall -Wextra)
DEAL_II_SETUP_TARGET(bg_fem)
