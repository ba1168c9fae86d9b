#pragma once
// The one parallel primitive of asperity (libigl's parallel_for shape, on OpenMP).
//
// Every body writes only the slots of its own index, so results do not depend on the
// number of threads or on the schedule; reductions are done afterwards in index order.
// The thread count of a loop is an argument (Threads); no loop changes the process setting.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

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

/// Calls body(begin, end) on `threads` threads for contiguous ranges that split [0, n) into
/// one piece per thread (none empty, none when n is 0; one piece when n is small): for passes whose
/// pieces each need a little set-up, such as a local count.
template <class Body>
void parallel_ranges(Threads threads, int64_t n, Body&& body, int64_t min_piece = 4096) {
  if (n <= 0) return;
  const int64_t pieces =
      std::clamp<int64_t>(n / std::max<int64_t>(min_piece, 1), 1, threads.resolve());
  parallel_for(
      threads, pieces, [&](int64_t p) { body(n * p / pieces, n * (p + 1) / pieces); }, int64_t{1});
}

/// The number of i in [0, n) with pred(i), counted on `threads` threads (an integer sum: the
/// same in any order).
template <class Pred>
int64_t parallel_count(Threads threads, int64_t n, Pred&& pred) {
  std::atomic<int64_t> total{0};
  parallel_ranges(threads, n, [&](int64_t begin, int64_t end) {
    int64_t count = 0;
    for (int64_t i = begin; i < end; ++i) count += pred(i) ? 1 : 0;
    total.fetch_add(count, std::memory_order_relaxed);
  });
  return total.load();
}

/// The number of elements of a from the front of merge(a, b) that the first d elements of
/// that merge hold (the rest of them come from b). std::merge's rule: on ties, a first.
template <class T, class Less>
int64_t merge_split(const T* a, int64_t na, const T* b, int64_t nb, int64_t d, Less& less) {
  int64_t lo = std::max<int64_t>(0, d - nb), hi = std::min(d, na);
  while (lo < hi) {
    const int64_t i = lo + (hi - lo) / 2, j = d - i;
    // a[i] would be taken before b[j - 1]: more of a belongs in front.
    if (j > 0 && !less(b[j - 1], a[i]))
      lo = i + 1;
    else
      hi = i;
  }
  return lo;
}

/// Sorts [first, last) (contiguous) on `threads` threads: std::sort of one piece per thread,
/// then rounds of pairwise std::merge, each merge split by output position into one part per
/// thread. The result is std::sort's whenever elements that compare equivalent are
/// identical (unique keys, or a less that compares whole values), which is the only case in
/// which any sort's result is defined: do not use it where equivalent elements differ and
/// their order matters. Equal for every thread count, the single-threaded std::sort included.
template <class It, class Less = std::less<>>
void parallel_sort(Threads threads, It first, It last, Less less = {}) {
  static_assert(std::contiguous_iterator<It>);
  using T = std::iter_value_t<It>;
  const int64_t n = last - first;
  const int t = threads.resolve();
  constexpr int64_t kMinPiece = int64_t{1} << 14;  // below this the threads cost more
  const int64_t pieces = std::min<int64_t>(t, n / kMinPiece);
  if (pieces < 2) {
    std::sort(first, last, less);
    return;
  }
  T* data = std::to_address(first);
  std::vector<int64_t> bound(static_cast<size_t>(pieces) + 1);
  for (int64_t p = 0; p <= pieces; ++p) bound[static_cast<size_t>(p)] = n * p / pieces;
  parallel_for(
      threads, pieces,
      [&](int64_t p) {
        std::sort(data + bound[static_cast<size_t>(p)], data + bound[static_cast<size_t>(p) + 1],
                  less);
      },
      int64_t{1});
  const auto buffer = std::make_unique_for_overwrite<T[]>(static_cast<size_t>(n));
  T* from = data;
  T* to = buffer.get();
  while (bound.size() > 2) {
    const int64_t runs = static_cast<int64_t>(bound.size()) - 1, pairs = (runs + 1) / 2;
    // Task (pair, part): part `part` of t of the output of merging runs 2 pair and 2 pair + 1
    // (a run without a partner is copied).
    parallel_for(
        threads, pairs * t,
        [&](int64_t task) {
          const auto q = static_cast<size_t>(2 * (task / t));
          const int64_t part = task % t;
          const int64_t begin = bound[q], mid = bound[std::min(q + 1, bound.size() - 1)],
                        end = bound[std::min(q + 2, bound.size() - 1)];
          const int64_t len = end - begin, d0 = len * part / t, d1 = len * (part + 1) / t;
          const T* a = from + begin;
          const T* b = from + mid;
          const int64_t na = mid - begin, nb = end - mid;
          const int64_t i0 = merge_split(a, na, b, nb, d0, less);
          const int64_t i1 = merge_split(a, na, b, nb, d1, less);
          std::merge(a + i0, a + i1, b + (d0 - i0), b + (d1 - i1), to + begin + d0, less);
        },
        int64_t{1});
    std::vector<int64_t> merged;
    for (size_t q = 0; q < bound.size(); q += 2) merged.push_back(bound[q]);
    if (merged.back() != n) merged.push_back(n);
    bound = std::move(merged);
    std::swap(from, to);
  }
  if (from != data)
    parallel_ranges(threads, n,
                    [&](int64_t b, int64_t e) { std::copy(from + b, from + e, data + b); });
}

}  // namespace asperity::detail
