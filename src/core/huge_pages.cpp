#include "core/huge_pages.h"

#include <cstdint>
#include <fstream>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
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

}  // namespace

void advise_huge_pages(void* storage, size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (storage == nullptr || bytes < kHugePageAdviceMin) return;
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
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
