#include "core/huge_pages.h"

#include "asperity/core/process_heap.h"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace asperity::detail {
namespace {

// Whether the kernel can give transparent huge pages at all: its mode is not "[never]".
// Read once; without the file (no THP, not Linux) the answer is no.
bool huge_pages_possible() {
  static const bool possible = [] {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    return std::getline(in, line) && line.find("[never]") == std::string::npos;
  }();
  return possible;
}

constexpr uintptr_t kHuge = uintptr_t{2} << 20;

}  // namespace

void advise_huge_pages(void* storage, size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (storage == nullptr || bytes < kHugePageAdviceMin) return;
  const auto begin = reinterpret_cast<uintptr_t>(storage);
  const uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (first >= last) return;
  try {
    if (!huge_pages_possible()) return;
  } catch (...) {
    return;  // the mode unreadable: no advice
  }
  void* const range = reinterpret_cast<void*>(first);
  // On failure (EINVAL without THP support) the range keeps its 4 KiB pages and its bytes.
  if (madvise(range, last - first, MADV_HUGEPAGE) != 0) return;
  // A heap block is often memory the process touched before (glibc reuses freed blocks below
  // its mmap threshold, which grows to 32 MiB as big blocks are freed): dropping those small
  // pages lets the first write fault in huge ones. The range lies inside the caller's block,
  // whose bytes are not yet meaningful.
  (void)madvise(range, last - first, MADV_DONTNEED);
#else
  (void)storage;
  (void)bytes;
#endif
}

}  // namespace asperity::detail

namespace asperity {

void tune_process_heap() noexcept {
#if defined(__GLIBC__) && defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr int kPad = 64 << 20;
  using detail::kHuge;
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(detail::kHugePageAdviceMin));
  mallopt(M_TOP_PAD, kPad);
  mallopt(M_TRIM_THRESHOLD, 2 * kPad);
  try {
    if (!detail::huge_pages_possible()) return;
  } catch (...) {
    return;
  }
  // A probe bigger than what is left at the heap's top makes glibc grow it now, by the probe
  // and the pad; everything from the probe to the new end is fresh, untouched memory except
  // glibc's own chunk headers, so it is advised as it is (no MADV_DONTNEED: that would drop
  // those headers). Where the heap cannot grow in place glibc maps elsewhere and the probe
  // lies above the break: no advice then.
  void* const probe = std::malloc(size_t{1} << 20);
  if (probe == nullptr) return;
  const uintptr_t first = (reinterpret_cast<uintptr_t>(probe) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t last = reinterpret_cast<uintptr_t>(sbrk(0)) & ~(kHuge - 1);
  // The range is at most what the growth made; anything larger (another allocator in front
  // of glibc's, whose blocks lie elsewhere) is not the heap's new top and is left alone.
  if (first < last && last - first <= size_t{kPad} + (size_t{1} << 20))
    (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  std::free(probe);
#endif
}

}  // namespace asperity
