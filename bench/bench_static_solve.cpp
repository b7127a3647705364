// The static FE solver's cost on the runs a calibration diagnosis makes (bench, not a
// test): the SSLA20 calibration tests as the diagnosis's scenario sets them up (no
// rupture, the rotation test gripped at 0.2 of the pitch, 1/20 degree or 1/3 % strain
// per increment), elastic and with the candidate laws (elasto-plastic rib, junction
// yielding in rotation). Prints the wall time per run (best and median of `repeats`),
// the increments and the dofs. Usage: bench_static_solve [repeats=5]
#include <deal.II/base/multithread_info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fem/calibration_tests.hpp"
#include "fem/product_file.hpp"

using namespace bg;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const fem::Product base = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm");
  struct Case {
    const char* name;
    fem::CalibrationTest test;
    bool plastic;
  };
  const std::vector<Case> cases = {{"single rib, elastic", fem::CalibrationTest::single_rib, false},
                                   {"single rib, elasto-plastic", fem::CalibrationTest::single_rib, true},
                                   {"single junction, elastic", fem::CalibrationTest::single_junction, false},
                                   {"in-plane rotation, elastic", fem::CalibrationTest::in_plane_rotation, false},
                                   {"in-plane rotation, yielding junction", fem::CalibrationTest::in_plane_rotation, true}};
  std::printf("%-38s %10s %10s %11s\n", "run (SSLA20, as the diagnosis sets it)", "increments", "best [ms]", "median [ms]");
  for (const auto& c : cases) {
    fem::Product p = base;
    fem::CalibrationSettings s;
    s.allow_rupture = false;
    s.rotation_grip_fraction = 0.2;
    const bool rotation = c.test == fem::CalibrationTest::in_plane_rotation;
    if (rotation) {
      s.max_angle_deg = 5.1;
      s.increments = static_cast<int>(std::ceil(s.max_angle_deg / 0.05));
      if (c.plastic) p.junction_rotation_yield = {1.2 * 3.14159265358979323846 / 180.0, 0.4};
    } else {
      s.max_strain = 0.09;
      s.increments = static_cast<int>(std::ceil(s.max_strain / 0.003));
      if (c.plastic) p.rib_yield = {0.03, 0.4};
    }
    std::vector<double> ms;
    std::size_t points = 0;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      const fem::CalibrationCurve curve = fem::run_calibration_test(c.test, p, s);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      points = curve.x.size();
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%-38s %10d %10.1f %11.1f   (%zu curve points)\n", c.name, s.increments, ms.front(), ms[ms.size() / 2],
                points);
  }
  return 0;
}
