#pragma once
// The one parallel primitive of asperity (libigl's parallel_for shape, on OpenMP).
//
// Every body writes only the slots of its own index, so results do not depend on the
// number of threads or on the schedule; reductions are done afterwards in index order.
// The thread count of a loop is an argument (Threads); no loop changes the process setting.

#include <cstdint>

#ifdef ASPERITY_WITH_OPENMP
#include <omp.h>
#endif

namespace asperity::detail {

/// Number of threads of the process setting (set_thread_count, OMP_NUM_THREADS).
inline int thread_count() {
#ifdef ASPERITY_WITH_OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Threads of one parallel loop: `count` > 0 uses exactly that many, 0 the process setting.
struct Threads {
  int count = 0;
  int resolve() const { return count > 0 ? count : thread_count(); }
};

/// Runs body(i, state) for i in [0, n) on `threads` threads, where each thread owns one
/// `state` made by make_state() (scratch buffers such as a WindowBuilder), created once per
/// thread and not per index. Dynamic scheduling in chunks because window sizes vary.
template <class MakeState, class Body>
void parallel_for(Threads threads, int64_t n, MakeState&& make_state, Body&& body,
                  int64_t chunk = 256) {
#ifdef ASPERITY_WITH_OPENMP
  const int t = threads.resolve();
  if (n > chunk && t > 1) {
#pragma omp parallel num_threads(t)
    {
      auto state = make_state();
#pragma omp for schedule(dynamic, chunk)
      for (int64_t i = 0; i < n; ++i) body(i, state);
    }
    return;
  }
#else
  (void)threads;
#endif
  auto state = make_state();
  for (int64_t i = 0; i < n; ++i) body(i, state);
}

/// Stateless variant.
template <class Body>
void parallel_for(Threads threads, int64_t n, Body&& body, int64_t chunk = 1024) {
  struct None {};
  parallel_for(
      threads, n, [] { return None{}; }, [&](int64_t i, None&) { body(i); }, chunk);
}

/// The same on the process setting's thread count.
template <class MakeState, class Body>
void parallel_for(int64_t n, MakeState&& make_state, Body&& body, int64_t chunk = 256) {
  parallel_for(Threads{}, n, make_state, body, chunk);
}
template <class Body>
void parallel_for(int64_t n, Body&& body, int64_t chunk = 1024) {
  parallel_for(Threads{}, n, body, chunk);
}

}  // namespace asperity::detail
