// detail::advise_huge_pages: a range advised before its first touch gets transparent huge
// pages where the kernel's THP mode allows them, and advice never changes a value.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "asperity/core/process_heap.h"
#include "core/huge_pages.h"

namespace asperity {
namespace {

// Above glibc's largest mmap threshold (32 MiB): the block is a fresh mapping, never reused
// heap memory that an earlier test may have touched with small pages.
constexpr size_t kBytes = size_t{64} << 20;

// The bracketed word of /sys/kernel/mm/transparent_hugepage/enabled, or "" without THP.
std::string thp_mode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(in, line)) return "";
  const auto open = line.find('['), close = line.find(']');
  return open == std::string::npos || close == std::string::npos
             ? ""
             : line.substr(open + 1, close - open - 1);
}

// The AnonHugePages (kB) of the mappings of /proc/self/smaps that overlap [p, p + n), or -1
// when the file cannot be read.
int64_t anon_huge_kb(const void* p, size_t n) {
  std::ifstream in("/proc/self/smaps");
  if (!in) return -1;
  const auto begin = reinterpret_cast<uintptr_t>(p), end = begin + n;
  int64_t total = 0;
  bool overlaps = false;
  std::string line;
  while (std::getline(in, line)) {
    uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      overlaps = lo < end && begin < hi;  // a mapping's first line: "lo-hi perms ..."
      continue;
    }
    if (overlaps && line.rfind("AnonHugePages:", 0) == 0)
      total += std::stoll(line.substr(line.find(':') + 1));
  }
  return total;
}

TEST(HugePages, AdvisedBufferTouchedAfterAdviceGetsHugePages) {
  const std::string mode = thp_mode();
  if (mode.empty() || mode == "never") GTEST_SKIP() << "transparent huge pages unavailable";
  std::vector<char> buffer;
  detail::resize_advised(buffer, kBytes, char{1});  // advised, then touched by the fill
  const int64_t kb = anon_huge_kb(buffer.data(), buffer.size());
  if (kb < 0) GTEST_SKIP() << "/proc/self/smaps unreadable";
  // At least one whole 2 MiB page lies inside 64 MiB wherever the block starts.
  EXPECT_GE(kb, 2048) << "THP mode " << mode;
  for (size_t i = 0; i < buffer.size(); i += 4096) ASSERT_EQ(buffer[i], 1);
}

// A block of the heap that was touched and freed before comes back with its small pages:
// they are dropped before the fill, so that it faults in huge ones.
TEST(HugePages, ReusedHeapBlockGetsHugePages) {
  const std::string mode = thp_mode();
  if (mode.empty() || mode == "never") GTEST_SKIP() << "transparent huge pages unavailable";
  constexpr size_t kReused = size_t{24} << 20;
  {
    // Freeing a mapped 25 MiB block raises glibc's mmap threshold above 24 MiB, so the next
    // two blocks come from the heap: the second reuses the first one's touched pages.
    std::vector<char> mapped(kReused + (size_t{1} << 20), char{2});
  }
  { std::vector<char> touched(kReused, char{3}); }
  std::vector<char> buffer;
  detail::resize_advised(buffer, kReused, char{1});
  const int64_t kb = anon_huge_kb(buffer.data(), buffer.size());
  if (kb < 0) GTEST_SKIP() << "/proc/self/smaps unreadable";
  EXPECT_GE(kb, 2048) << "THP mode " << mode;
  for (size_t i = 0; i < buffer.size(); i += 4096) ASSERT_EQ(buffer[i], 1);
}

// The control: in "madvise" mode, the same buffer without the advice has no huge page, so the
// test above measures the advice (it fails if advise_huge_pages does nothing).
TEST(HugePages, UnadvisedBufferHasNoneInMadviseMode) {
  if (thp_mode() != "madvise") GTEST_SKIP() << "THP mode is not madvise";
  std::vector<char> buffer(kBytes, char{1});
  const int64_t kb = anon_huge_kb(buffer.data(), buffer.size());
  if (kb < 0) GTEST_SKIP() << "/proc/self/smaps unreadable";
  EXPECT_EQ(kb, 0);
}

// tune_process_heap, in a process of its own (it sets the whole process's malloc): a block
// below the mmap threshold then comes from the advised heap and gets huge pages; without it
// the same block gets none in "madvise" mode (the control: the test measures the tuning).
// Exit code 0 when the block's huge pages are as expected.
[[noreturn]] void touch_small_block(bool tuned) {
  if (tuned) tune_process_heap();
  std::vector<char> block(size_t{3} << 20, char{1});  // 3 MiB, below detail::kHugePageAdviceMin
  const int64_t kb = anon_huge_kb(block.data(), block.size());
  std::exit((tuned ? kb >= 2048 : kb == 0) ? 0 : 1);
}

TEST(HugePages, TunedProcessHeapGivesSmallBlocksHugePages) {
#if defined(__SANITIZE_ADDRESS__) || !defined(__GLIBC__)
  GTEST_SKIP() << "not glibc's malloc";
#else
  if (thp_mode() != "madvise") GTEST_SKIP() << "THP mode is not madvise";
  const char probe = 0;
  if (anon_huge_kb(&probe, 1) < 0) GTEST_SKIP() << "/proc/self/smaps unreadable";
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process, not a fork of this one
  EXPECT_EXIT(touch_small_block(true), ::testing::ExitedWithCode(0), "");
  EXPECT_EXIT(touch_small_block(false), ::testing::ExitedWithCode(0), "");
#endif
}

TEST(HugePages, ResizeAdvisedIsResize) {
  // Growing keeps the prefix and fills the rest with the value, as std::vector::resize.
  std::vector<int32_t> v = {7, 8, 9};
  detail::resize_advised(v, size_t{3} << 20, int32_t{-1});  // 12 MiB: advised
  ASSERT_EQ(v.size(), size_t{3} << 20);
  EXPECT_EQ(v[0], 7);
  EXPECT_EQ(v[2], 9);
  EXPECT_EQ(v[3], -1);
  EXPECT_EQ(v.back(), -1);
  // Shrinking, and small or empty ranges (not advised) are plain.
  detail::resize_advised(v, 2);
  EXPECT_EQ(v, (std::vector<int32_t>{7, 8}));
  std::vector<double> small;
  detail::resize_advised(small, 5, 0.5);
  EXPECT_EQ(small, std::vector<double>(5, 0.5));
  detail::advise_huge_pages(nullptr, kBytes);  // no effect, no error
  detail::advise_huge_pages(small.data(), sizeof(double) * small.size());
}

}  // namespace
}  // namespace asperity
