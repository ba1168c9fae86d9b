#pragma once
// The one parallel primitive of asperity (libigl's parallel_for shape, on OpenMP).
//
// Every body writes only the slots of its own index, so results do not depend on the
// number of threads or on the schedule; reductions are done afterwards in index order.
// The thread count of a loop is an argument (Threads); no loop changes the process setting.

#include <atomic>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>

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
///
/// An exception must not leave an OpenMP region (that calls std::terminate): each one is
/// caught, the loop skips the indices above the lowest that threw, and the exception of the
/// lowest index is rethrown on the calling thread, so which error a caller sees does not
/// depend on the thread count either (every index below it still runs). One thrown by
/// make_state() counts as thrown at index -1.
template <class MakeState, class Body>
void parallel_for(Threads threads, int64_t n, MakeState&& make_state, Body&& body,
                  int64_t chunk = 256) {
#ifdef ASPERITY_WITH_OPENMP
  const int t = threads.resolve();
  if (n > chunk && t > 1) {
    std::atomic<int64_t> lowest{std::numeric_limits<int64_t>::max()};
    std::exception_ptr error;
    std::mutex error_mutex;
    const auto keep = [&](int64_t i) {
      const std::lock_guard lock(error_mutex);
      if (i < lowest.load()) {
        lowest.store(i);
        error = std::current_exception();
      }
    };
#pragma omp parallel num_threads(t)
    {
      std::optional<decltype(make_state())> state;
      try {
        state.emplace(make_state());
      } catch (...) {
        keep(-1);
      }
#pragma omp for schedule(dynamic, chunk)
      for (int64_t i = 0; i < n; ++i) {
        if (!state || i > lowest.load(std::memory_order_relaxed)) continue;
        try {
          body(i, *state);
        } catch (...) {
          keep(i);
        }
      }
    }
    if (error) std::rethrow_exception(error);
    return;
  }
#else
  (void)threads, (void)chunk;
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
