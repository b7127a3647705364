cmake_minimum_required(VERSION 3.18)
project(ballastgrid LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
# deal.II (Debian) links the OpenMPI build of HDF5; use the same one everywhere so an
# executable never carries two HDF5 libraries.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(MPI REQUIRED COMPONENTS C)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GTest REQUIRED)
# deal.II is needed by apps (ParameterHandler) and fem/. dem/ never sees it.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/deal.II/cmake)
# Debian's deal.II configuration carries the package build's own flags (-g -O2
# -fstack-protector-strong -D_FORTIFY_SOURCE=2 ...) and a release -O2, which
# DEAL_II_SETUP_TARGET puts after CMAKE_CXX_FLAGS_RELEASE: fem/, coupling/ and the apps
# were built at -O2 with stack canaries while dem/ had -O3. Off: those flags dropped and
# the release level made ours.
option(BG_KEEP_DEALII_PACKAGE_FLAGS "compile deal.II targets with the deal.II package's own build flags" ON)
if(NOT BG_KEEP_DEALII_PACKAGE_FLAGS)
  foreach(flag "-g" "-O2" "-fstack-protector-strong" "-D_FORTIFY_SOURCE=2")
    string(REPLACE " ${flag} " " " DEAL_II_CXX_FLAGS " ${DEAL_II_CXX_FLAGS} ")
  endforeach()
  string(REGEX REPLACE " -ffile-prefix-map=[^ ]*" "" DEAL_II_CXX_FLAGS "${DEAL_II_CXX_FLAGS}")
  string(REPLACE "-O2" "-O3" DEAL_II_CXX_FLAGS_RELEASE "${DEAL_II_CXX_FLAGS_RELEASE}")
endif()

enable_testing()

add_subdirectory(dem)
add_subdirectory(fem)
add_subdirectory(coupling)
add_subdirectory(diagnosis)
add_subdirectory(apps)
add_subdirectory(bench)
add_subdirectory(validation)
add_subdirectory(tests)
