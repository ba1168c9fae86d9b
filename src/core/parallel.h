#pragma once
// The one parallel primitive of asperity (libigl's parallel_for shape, on OpenMP).
//
// Every body writes only the slots of its own index, so results do not depend on the
// number of threads or on the schedule; reductions are done afterwards in index order.

#include <cstdint>

#ifdef ASPERITY_WITH_OPENMP
#include <omp.h>
#endif

namespace asperity::detail {

/// Number of threads a parallel loop will use.
inline int thread_count() {
#ifdef ASPERITY_WITH_OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Runs body(i, state) for i in [0, n), where each thread owns one `state` made by
/// make_state() (scratch buffers such as a WindowBuilder), created once per thread and
/// not per index. Dynamic scheduling in chunks because window sizes vary.
template <class MakeState, class Body>
void parallel_for(int64_t n, MakeState&& make_state, Body&& body, int64_t chunk = 256) {
#ifdef ASPERITY_WITH_OPENMP
  if (n > chunk && thread_count() > 1) {
#pragma omp parallel
    {
      auto state = make_state();
#pragma omp for schedule(dynamic, chunk)
      for (int64_t i = 0; i < n; ++i) body(i, state);
    }
    return;
  }
#endif
  auto state = make_state();
  for (int64_t i = 0; i < n; ++i) body(i, state);
}

/// Stateless variant.
template <class Body>
void parallel_for(int64_t n, Body&& body, int64_t chunk = 1024) {
  struct None {};
  parallel_for(
      n, [] { return None{}; }, [&](int64_t i, None&) { body(i); }, chunk);
}

}  // namespace asperity::detail
