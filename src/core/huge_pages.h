#pragma once
// Transparent huge pages for the big arrays that the roughness kernels read at random.
//
// The window builder's breadth-first loop, the smoothing's edge points and the adjacency
// lookups load one small record per neighbour from arrays of tens to hundreds of MB: on a
// large mesh nearly every load misses the TLB with 4 KiB pages, and a 2 MiB page covers 512
// times as much. Where the kernel's THP mode is "madvise" (the common default) nothing gets
// huge pages unless it asks, so the allocation sites of those arrays ask here, before the
// first touch: a page already faulted in is only collapsed later, if ever, by khugepaged.
// This is advice only: it never fails, changes no value, and does nothing when THP is
// "never", on other systems, or for small ranges.

#include <cstddef>
#include <vector>

namespace asperity::detail {

/// Ranges below this are not advised: the 2 MiB-aligned part of a smaller heap block is
/// at most one page, and a small array is not TLB-bound.
inline constexpr size_t kHugePageAdviceMin = size_t{4} << 20;

/// madvise(MADV_HUGEPAGE) the 2 MiB-aligned pages inside [p, p + bytes), when bytes is at
/// least kHugePageAdviceMin; otherwise, or where the call does not exist, nothing. Errors
/// (THP compiled out, an old kernel) are ignored: the pages stay 4 KiB.
void advise_huge_pages(const void* p, size_t bytes) noexcept;

/// v.resize(n, value), with the storage advised for huge pages before resize touches it
/// (reserve, advise, resize). For a vector of fewer than n elements that is allocated or
/// grown here; an existing prefix is copied as by resize.
template <class T, class A>
void resize_advised(std::vector<T, A>& v, size_t n, const T& value = T()) {
  if (v.capacity() < n) {
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.resize(n, value);
}

}  // namespace asperity::detail
