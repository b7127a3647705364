// An OpenMP team of nt threads, or none when nt <= 1.
//
// libgomp (GCC 12) ends every parallel region, a one-thread team's included, with a
// futex wake: a system call per region. The coupled step opens a dozen regions, and the
// small boxes (the CI box, the diagnosis runs side by side on one thread each) run them
// with one thread: measured on the reduced pull-out box, 2.4 such calls per DEM step,
// ~20 % of its wall clock on this VM (strace -c; perf: kernel and libgomp). With nt <= 1
// the body is called directly; its orphaned `omp for`, `omp barrier` and `omp single`
// then bind to no team and run serially (OpenMP 5, 2.4 "orphaned constructs"), and
// omp_get_thread_num() / omp_get_num_threads() give 0 / 1, so a body written for a team
// needs no second serial version. Header-only, no dependencies: shared by dem/, fem/
// and coupling/.
#pragma once

namespace bg {

template <class Body>
inline void omp_team(int nt, Body&& body) {
  if (nt > 1) {
#pragma omp parallel num_threads(nt)
    body();
  } else {
    body();
  }
}

}  // namespace bg
