# dem/: the discrete-element engine. Plain C++17 + Eigen + OpenMP + HDF5; no deal.II.
# (HDF5 is Debian's OpenMPI build, the one deal.II uses; dem itself never calls MPI.)
file(GLOB DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bg_dem STATIC ${DEM_SOURCES})
target_include_directories(bg_dem PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(bg_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_compile_options(bg_dem PRIVATE -Wall -Wextra)
