// GoogleTest main for the diagnosis tests: the FE calibration tests they simulate use
// deal.II's PETSc wrappers, which need MPI and PETSc set up.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
