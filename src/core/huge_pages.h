#pragma once
// Transparent huge pages for the big arrays that the roughness kernels read at random.
//
// The window builder's breadth-first loop, the smoothing's edge points and the adjacency
// lookups load one small record per neighbour from arrays of tens to hundreds of MB: on a
// large mesh nearly every load misses the TLB with 4 KiB pages, and a 2 MiB page covers 512
// times as much. Where the kernel's THP mode is "madvise" (the common default) nothing gets
// huge pages unless it asks, so the allocation sites of those arrays ask here, before the
// arrays are written. This is advice only: it never fails, changes no result, and does
// nothing when THP is "never", on other systems, or for small ranges.

#include <cstddef>
#include <vector>

namespace asperity::detail {

/// Ranges below this are not advised: the 2 MiB-aligned part of a smaller block is at most
/// one page, and a small array is not TLB-bound.
inline constexpr size_t kHugePageAdviceMin = size_t{4} << 20;

/// Asks for 2 MiB pages for the 2 MiB-aligned part of [storage, storage + bytes), storage
/// that the caller has not written yet (freshly allocated, uninitialised): madvise
/// MADV_HUGEPAGE, then MADV_DONTNEED of that part, whose pages may have been touched by an
/// earlier owner of the heap block (a touched page is only collapsed later, if ever, by
/// khugepaged). Its bytes are unspecified afterwards (they read as zero). Nothing below
/// kHugePageAdviceMin, when THP is "never" or absent, or off Linux; errors are ignored.
void advise_huge_pages(void* storage, size_t bytes) noexcept;

/// Reserves room for n elements of v, the new storage advised for huge pages before anything
/// writes it.
template <class T, class A>
void reserve_advised(std::vector<T, A>& v, size_t n) {
  if (v.capacity() >= n) return;
  v.reserve(n);
  advise_huge_pages(v.data() + v.size(), (n - v.size()) * sizeof(T));
}

/// v.resize(n, value) on advised storage.
template <class T, class A>
void resize_advised(std::vector<T, A>& v, size_t n, const T& value) {
  reserve_advised(v, n);
  v.resize(n, value);
}

/// v.resize(n) on advised storage: the new elements as resize makes them (zero for a
/// std::allocator, left unwritten for Adjacency's UninitVector, whose arrays the builder
/// fills in full on the threads).
template <class T, class A>
void resize_advised(std::vector<T, A>& v, size_t n) {
  reserve_advised(v, n);
  v.resize(n);
}

}  // namespace asperity::detail
