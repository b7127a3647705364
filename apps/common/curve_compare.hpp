// Comparison of two recorded curves y(x) (calibration curves, pull-out curves): both
// are linearly interpolated on the union of their abscissae inside a common range, and
// the difference is measured there.
#pragma once
#include <vector>

namespace bg::apps {

struct Curve {
  std::vector<double> x, y;  ///< x increasing (ties allowed)
};

/// y at x by linear interpolation; outside the recorded range, the end values.
double interpolate(const Curve& c, double x);

struct CurveDifference {
  double x0 = 0, x1 = 0;  ///< the range compared
  double max_abs = 0;     ///< max |y_a - y_b| over the range
  double rms = 0;         ///< RMS of y_a - y_b over the range (trapezoidal, in x)
  double at_x = 0;        ///< where the largest difference is
  std::vector<double> x, ya, yb;  ///< the common abscissae and both curves on them
};

/// The difference of a and b over [x0, x1] (clipped to where both are recorded).
CurveDifference compare_curves(const Curve& a, const Curve& b, double x0, double x1);
/// As compare_curves, but a range the curves do not share gives an empty difference
/// (x1 <= x0) instead of an error: a run stopped at 20 mm has no 20-60 mm part, also
/// when its last abscissa is 20 mm plus round-off (a shared range narrower than 1e-6 of
/// the curves' span counts as none).
CurveDifference compare_curves_where_shared(const Curve& a, const Curve& b, double x0, double x1);

}  // namespace bg::apps
