// GoogleTest main for tests that use DOLFINx/PETSc: quiet logging, PETSc (and MPI)
// initialized around the tests.
#include <dolfinx/common/log.h>
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  loguru::g_stderr_verbosity = loguru::Verbosity_WARNING;
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  int r = RUN_ALL_TESTS();
  PetscFinalize();
  return r;
}
