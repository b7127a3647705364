// Whether other processes leave fewer free cores than a run's solver threads. The DEM's
// threads meet at barriers several times a step; when another process holds one of their
// cores, every step waits for the descheduled thread's next time slice, so a two-thread
// run beside other busy processes crawls (measured on this project's 2-core VM: the reduced
// box's preparation, 230 000 steps, 14 s alone on two threads, 370-449 s on two threads
// beside two one-thread pull-out runs). The count is the kernel's runnable tasks at the
// moment the run starts (/proc/loadavg's fourth field, `running/total`; the reader itself is
// one of them), so it warns, it does not decide.
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace bg::apps {

/// The warning for `threads` solver threads on `cores` cores, given /proc/loadavg's text
/// (`load1 load5 load15 running/total last_pid`); empty when they fit or the text is not
/// understood.
inline std::string busy_machine_warning(int threads, int cores, const std::string& loadavg) {
  if (threads <= 1 || cores <= 0) return "";
  std::istringstream in(loadavg);
  double l1 = 0, l5 = 0, l15 = 0;
  long running = 0, total = 0;
  char slash = 0;
  if (!(in >> l1 >> l5 >> l15 >> running >> slash >> total) || slash != '/' || running < 1) return "";
  const long others = running - 1;  // (this process, single-threaded while it reads)
  if (others + threads <= cores) return "";
  return "warning: " + std::to_string(others) + " other task(s) running on this machine's " + std::to_string(cores) +
         " core(s): the " + std::to_string(threads) +
         " solver threads would wait for each other at every step (a two-thread run beside other busy "
         "processes can take 25 times longer); set Solver/threads = 1, or run it alone";
}

/// busy_machine_warning for this machine now (empty where /proc/loadavg is not readable).
inline std::string busy_machine_warning(int threads) {
  std::ifstream f("/proc/loadavg");
  std::stringstream s;
  s << f.rdbuf();
  return busy_machine_warning(threads, static_cast<int>(std::thread::hardware_concurrency()), s.str());
}

}  // namespace bg::apps
