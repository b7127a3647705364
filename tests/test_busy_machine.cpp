// The busy-machine warning of the apps (apps/common/busy_machine.hpp) on given
// /proc/loadavg texts: two solver threads on two cores with two other tasks running warn
// and name the entry to change; alone, on one thread, or on more cores they do not; a
// text it cannot read gives no warning rather than a wrong one.
#include <gtest/gtest.h>

#include "apps/common/busy_machine.hpp"

using bg::apps::busy_machine_warning;

TEST(BusyMachine, WarnsWhenOtherTasksHoldTheCores) {
  const std::string busy = "2.41 2.10 1.30 3/412 98765\n";  // two others beside the reader
  const std::string w = busy_machine_warning(2, 2, busy);
  EXPECT_NE(w.find("2 other task(s)"), std::string::npos) << w;
  EXPECT_NE(w.find("Solver/threads = 1"), std::string::npos) << w;
  EXPECT_TRUE(busy_machine_warning(1, 2, busy).empty());
  EXPECT_TRUE(busy_machine_warning(2, 4, busy).empty());
  EXPECT_FALSE(busy_machine_warning(2, 3, busy).empty());
  EXPECT_TRUE(busy_machine_warning(2, 2, "0.02 0.10 0.20 1/300 4242\n").empty());
  EXPECT_TRUE(busy_machine_warning(2, 2, "").empty());
  EXPECT_TRUE(busy_machine_warning(2, 2, "garbage").empty());
  EXPECT_TRUE(busy_machine_warning(2, 2, "1.0 1.0 1.0 3-412 5").empty());
}
