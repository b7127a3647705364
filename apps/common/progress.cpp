#include "progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace bg::apps {

ProgressBar::ProgressBar() : tty_(::isatty(STDERR_FILENO)) {}

void ProgressBar::update(const std::string& label, double fraction, const std::string& extra) {
  const auto now = Clock::now();
  if (label != label_) {
    if (!label_.empty() && tty_) std::fputc('\n', stderr);
    label_ = label;
    start_ = now;
    last_decile_ = -1;
    last_draw_ = now - std::chrono::seconds(1);
  }
  fraction = std::fmin(std::fmax(fraction, 0.0), 1.0);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 1e-3 ? elapsed * (1 - fraction) / fraction : -1;
  char eta_s[32];
  if (eta >= 0) std::snprintf(eta_s, sizeof eta_s, "ETA %5.0f s", eta);
  else std::snprintf(eta_s, sizeof eta_s, "ETA     ? s");
  if (tty_) {
    if (std::chrono::duration<double>(now - last_draw_).count() < 0.25 && fraction < 1) return;
    last_draw_ = now;
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::string bar(filled, '#');
    bar.resize(width, '-');
    std::fprintf(stderr, "\r%-44.44s [%s] %3.0f%% %s %s\033[K", label.c_str(), bar.c_str(),
                 100 * fraction, eta_s, extra.c_str());
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(fraction * 10);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %3.0f%% (%.1f s elapsed, %s) %s\n", label.c_str(), 100 * fraction,
                 elapsed, eta_s, extra.c_str());
  }
}

void ProgressBar::finish() {
  if (tty_ && !label_.empty()) std::fputc('\n', stderr);
  label_.clear();
}

}  // namespace bg::apps
