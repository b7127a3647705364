// Putting a recording and a simulation on one control axis, the recording's noise, and
// where their difference is significant (plain C++).
//
// Noise. With repeats, the recorded curve is their mean on the first repeat's control
// points (linear interpolation, over the range all repeats cover) and each point's
// standard error is the repeats' scatter there / sqrt(R) (specimen-to-specimen variation
// included). Without repeats, the noise is estimated from the curve itself by the
// difference-based estimator of Gasser, Sroka & Jennen-Steinmetz (1986, Biometrika 73):
// e_i = a_i y_{i-1} + b_i y_{i+1} - y_i with a_i, b_i the linear-interpolation weights
// removes any locally linear signal, and sigma = 1.4826 MAD(e_i / c_i), c_i^2 = a_i^2 +
// b_i^2 + 1 (the MAD makes it robust against kinks such as a rupture). A floor of
// 1e-3 of the channel's largest |y| keeps a noise-free (synthetic) curve usable.
//
// Locating. z_i = (y_i - m_i) / sigma_i. A point is flagged when the mean of z over a
// centred window of w points exceeds `threshold` / sqrt(w) in magnitude (a
// `threshold`-sigma excess of the window mean); consecutive flagged points of one sign
// form a range, ranges shorter than w points are dropped. Each range reports its onset
// and end, the sign (recording above model: the model under-predicts), the mean
// relative difference sum(y - m) / sum(|y|), and the range's z = sum z / sqrt(n).
//
// Model discrepancy. A model may carry its own scatter (a DEM's sample-to-sample
// variation: another sample shifts whole stretches of the curve, not single points). As
// white noise it would be averaged away by the window test and by chi^2; it is instead a
// correlated error, covariance C_ij = sigma_i^2 delta_ij + s^2 exp(-|x_i - x_j| / l)
// (an Ornstein-Uhlenbeck process of standard deviation s and correlation length l;
// Kennedy & O'Hagan 2001, J. R. Stat. Soc. B 63, for model discrepancy as a Gaussian
// process). Then chi^2 = r^T C^-1 r = |L^-1 r|^2 (C = L L^T, Cholesky), and a window's
// test uses the variance of its sum of residuals, 1^T C_w 1, in place of sum sigma_i^2
// (identical without a discrepancy).
#pragma once
#include <string>
#include <vector>

#include "recording.hpp"

namespace bg::diagnosis {

/// One channel of the recording, ready for comparison.
struct ObservedChannel {
  std::string name;
  std::vector<double> x, y, sigma;  ///< control, value, standard error of the value
  double noise = 0.0;               ///< typical sigma (median)
  std::string noise_source;         ///< "repeats (R)" or "difference estimator"
  int repeats = 1;
  /// Correlated model discrepancy (see above): s and l; set by set_model_discrepancy.
  double model_sigma = 0.0, correlation_length = 0.0;
  std::vector<double> cholesky;  ///< lower factor of C, row-major n x n; empty: diagonal
};

/// Adds a model discrepancy of standard deviation `s` and correlation length `l` to c
/// (l = 0: independent per point, added to sigma in quadrature).
void set_model_discrepancy(ObservedChannel& c, double s, double l);

/// The whitened residual L^-1 (y - m), or (y - m) / sigma without a discrepancy; all NaN
/// where the model is NaN anywhere (a failed simulation).
std::vector<double> whitened_residual(const ObservedChannel& c, const std::vector<double>& m);

/// Linear interpolation of (x, y) at xq; NaN outside [x.front(), x.back()].
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq);

/// Difference-based noise of one curve (see above).
double difference_noise(const std::vector<double>& x, const std::vector<double>& y);

/// The channel `name` of r over control in [x0, x1] (the whole recording by default).
ObservedChannel observe(const Recording& r, const std::string& name, double x0 = -1e300, double x1 = 1e300);

struct LocatedRange {
  double x0 = 0.0, x1 = 0.0;
  int sign = 0;           ///< +1: recording above the model (it under-predicts), -1: over
  double relative = 0.0;  ///< sum(y - m) / sum(|y|) over the range [-]
  double z = 0.0;         ///< significance of the range mean [sigma]
  int points = 0;
};

/// Ranges where model m (at the channel's points) differs significantly from it.
std::vector<LocatedRange> locate(const ObservedChannel& c, const std::vector<double>& m,
                                 double threshold = 4.0, int window = 0);

/// RMS of y - m over the points with x in [x0, x1] (all when x0 > x1).
double rms_difference(const ObservedChannel& c, const std::vector<double>& m, double x0 = 1, double x1 = 0);

/// chi^2 = r^T C^-1 r over all points (sum ((y - m) / sigma)^2 without a discrepancy).
double chi_square(const ObservedChannel& c, const std::vector<double>& m);

/// One sentence on a range, e.g. "from 19 mm to 60 mm the model under-predicts force by
/// 24 % (12 sigma)"; `scale`/`unit` convert the control for display.
std::string describe(const LocatedRange& r, const std::string& channel, double scale, const std::string& unit);

}  // namespace bg::diagnosis
