// A progress bar with ETA on stderr for long phases (redrawn in place on a terminal,
// one line per 10 % otherwise, e.g. in CI logs).
#pragma once
#include <chrono>
#include <string>

namespace bg::apps {

class ProgressBar {
 public:
  ProgressBar();
  /// `fraction` of the current task `label` is done; `extra` is appended.
  void update(const std::string& label, double fraction, const std::string& extra = "");
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  bool tty_;
  std::string label_;
  Clock::time_point start_, last_draw_;
  int last_decile_ = -1;
};

}  // namespace bg::apps
