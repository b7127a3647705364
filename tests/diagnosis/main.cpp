// GoogleTest main for the diagnosis tests (deal.II's task threads off, as in the apps).
#include <deal.II/base/multithread_info.h>
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);  // deal.II's own task threads off (ours are explicit)
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
