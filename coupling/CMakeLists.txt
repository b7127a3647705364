# coupling/: where dem/ (particles) and fem/ (the FE grid) meet: the bonded-ball grid
# (laid out like the FE grid) and, with issue 5, the particle-rib contact.
file(GLOB COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bg_coupling STATIC ${COUPLING_SOURCES})
target_include_directories(bg_coupling PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bg_coupling PUBLIC bg_dem bg_fem OpenMP::OpenMP_CXX)
target_compile_options(bg_coupling PRIVATE -Wall -Wextra)
