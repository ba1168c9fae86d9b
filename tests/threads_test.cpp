// No library call changes the process thread count: the codec (and the roughness loops it
// runs) take their thread count as an option, and the process setting stays the caller's.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"
#include "cli_runner.h"
#include "core/parallel.h"
#include "flat_json.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

// A process setting that no default can produce by accident (the machine may have 2 cores),
// restored at the end of each test.
constexpr int kProcessThreads = 3;

class Threads : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef ASPERITY_WITH_OPENMP
    GTEST_SKIP() << "built without OpenMP: the thread count is always 1";
#endif
    set_thread_count(kProcessThreads);
    ASSERT_EQ(thread_count(), kProcessThreads);
    mesh_ = shapes::geodesic_sphere(6, 1.0);
    shapes::jitter(mesh_, 0.01, 5);
  }
  void TearDown() override {
    set_thread_count(0);
  }
  TriMesh mesh_;
};

TEST_F(Threads, EncodeMeshKeepsTheProcessThreadCount) {
  for (const QuantizationMode mode :
       {QuantizationMode::Static, QuantizationMode::TwoLevel, QuantizationMode::Continuous}) {
    CodecOptions o;
    o.mode = mode;
    o.threads = 1;
    const std::vector<uint8_t> one = encode_mesh(mesh_, o);
    EXPECT_EQ(thread_count(), kProcessThreads) << static_cast<int>(mode);
    o.threads = 0;  // the process setting
    EXPECT_EQ(encode_mesh(mesh_, o), one) << "the stream depends on the thread count";
    EXPECT_EQ(thread_count(), kProcessThreads);
  }
}

TEST_F(Threads, EncodeMeshThatThrowsKeepsTheProcessThreadCount) {
  CodecOptions o;
  o.mode = QuantizationMode::TwoLevel;
  o.threads = 1;
  o.scale = 0.5;  // out of range
  EXPECT_THROW(encode_mesh(mesh_, o), InvalidInput);
  EXPECT_EQ(thread_count(), kProcessThreads);
  o.scale = 0.01;
  TriMesh bad = mesh_;
  bad.V(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(encode_mesh(bad, o), InvalidInput);
  EXPECT_EQ(thread_count(), kProcessThreads);
}

// The option is local (the process setting stays) and the map does not depend on it: one
// thread, two, and the process setting of three give the same bits. On a machine that will
// not give two threads the comparison would be of one thread with itself: skipped.
TEST_F(Threads, RoughnessThreadsOptionIsHonouredAndLocal) {
  const bool two = test_support::two_threads_available();
  set_thread_count(kProcessThreads);  // two_threads_available() resets it
  if (!two) GTEST_SKIP() << test_support::kNoTwoThreads;
  RoughnessOptions o;
  o.threads = 1;
  const Roughness one = compute_roughness(mesh_, o);
  EXPECT_EQ(thread_count(), kProcessThreads);
  o.threads = 2;
  const Roughness pair = compute_roughness(mesh_, o);
  EXPECT_EQ(thread_count(), kProcessThreads);
  o.threads = 0;
  const Roughness process = compute_roughness(mesh_, o);
  EXPECT_EQ(one.roughness, pair.roughness);
  EXPECT_EQ(one.kav_smoothed, pair.kav_smoothed);
  EXPECT_EQ(one.roughness, process.roughness);
  EXPECT_GT(one.roughness.maxCoeff(), 0.0);  // a map, not zeros
  o.threads = -1;
  EXPECT_THROW(compute_roughness(mesh_, o), InvalidInput);
}

TEST_F(Threads, ParallelForRunsOnTheThreadsItIsGiven) {
#ifdef ASPERITY_WITH_OPENMP
  for (const int wanted : {1, 2}) {
    std::atomic<int> widest{0};
    detail::parallel_for(detail::Threads{wanted}, 100000, [&](int64_t) {
      const int n = omp_get_num_threads();
      int seen = widest.load();
      while (n > seen && !widest.compare_exchange_weak(seen, n)) {
      }
    });
    EXPECT_EQ(widest.load(), wanted);
    EXPECT_EQ(thread_count(), kProcessThreads);
  }
#endif
}

TEST_F(Threads, CompressReportsTheThreadsItWasGiven) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("asperity_threads_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_mesh((dir / "in.off").string(), mesh_);
  const std::string json = (dir / "out.json").string();
  const auto r = test_support::run_cli("compress " + (dir / "in.off").string() + " -o " +
                                       (dir / "out.asp").string() +
                                       " --mode two-level --threads 1 --json " + json);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(test_support::FlatJson(test_support::slurp(json)).number("threads"), 1)
      << test_support::slurp(json);
  fs::remove_all(dir);
}

// An exception thrown inside a parallel loop reaches the caller (before the fix it left the
// OpenMP region and called std::terminate: this test aborted). The one of the lowest index is
// rethrown whatever the thread count, and the indices below it all ran.
TEST_F(Threads, ParallelForRethrowsTheLowestIndexOnTheCaller) {
  for (const int threads : {1, 2, 4}) {
    const int64_t n = 20000;
    std::vector<std::atomic<int>> ran(n);
    try {
      detail::parallel_for(detail::Threads{threads}, n, [&](int64_t i) {
        ran[i].store(1);
        if (i == 7777 || i == 15000 || i == 19999)
          throw InvalidInput("failed at " + std::to_string(i));
      });
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const InvalidInput& e) {
      EXPECT_STREQ(e.what(), "failed at 7777") << threads << " threads";
    }
    int below = 0;
    for (int64_t i = 0; i < 7777; ++i) below += ran[i].load();
    EXPECT_EQ(below, 7777) << threads << " threads";
  }
  // A failing make_state() is an error of the loop too.
  EXPECT_THROW(detail::parallel_for(
                   detail::Threads{2}, 5000, []() -> int { throw InvalidInput("no scratch"); },
                   [](int64_t, int&) {}, 64),
               InvalidInput);
}

// parallel_sort is std::sort whenever equivalent elements are identical: values with many
// ties (small ranges), sizes around the piece and part boundaries, odd run counts (3 and 7
// threads), a comparator on a key with a tie-break; and std::merge's order is kept inside.
TEST_F(Threads, ParallelSortEqualsStdSort) {
  std::mt19937_64 rng(22);
  for (const int64_t n : {int64_t{0}, int64_t{1}, int64_t{5000}, int64_t{1} << 15,
                          (int64_t{1} << 15) + 1, int64_t{100003}, int64_t{250000}}) {
    for (const int range : {3, 1000, 1 << 30}) {
      std::vector<std::pair<int, int>> values(static_cast<size_t>(n));
      for (auto& [a, b] : values) {
        a = static_cast<int>(rng() % static_cast<uint64_t>(range));
        b = static_cast<int>(rng() % 4);
      }
      std::vector<std::pair<int, int>> expected = values;
      std::sort(expected.begin(), expected.end());
      for (const int threads : {1, 2, 3, 7}) {
        std::vector<std::pair<int, int>> got = values;
        detail::parallel_sort(detail::Threads{threads}, got.begin(), got.end());
        EXPECT_EQ(got, expected) << n << " values in [0, " << range << "), " << threads
                                 << " threads";
      }
      // Indices sorted by a key with the index as tie-break: unique keys, so one order.
      std::vector<int32_t> order(static_cast<size_t>(n));
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int32_t>(i);
      std::vector<int32_t> by_key = order;
      const auto less = [&](int32_t x, int32_t y) {
        return values[x].first != values[y].first ? values[x].first > values[y].first : x < y;
      };
      std::stable_sort(by_key.begin(), by_key.end(),
                       [&](int32_t x, int32_t y) { return values[x].first > values[y].first; });
      for (const int threads : {2, 3, 7}) {
        std::vector<int32_t> got = order;
        detail::parallel_sort(detail::Threads{threads}, got.begin(), got.end(), less);
        EXPECT_EQ(got, by_key) << n << " indices, " << threads << " threads";
      }
    }
  }
}

TEST_F(Threads, MergeSplitCutsWhereStdMergeDoes) {
  std::mt19937_64 rng(7);
  for (int round = 0; round < 200; ++round) {
    std::vector<std::pair<int, int>> a(rng() % 40), b(rng() % 40);
    for (auto& x : a) x = {static_cast<int>(rng() % 5), 0};  // .second: which input
    for (auto& x : b) x = {static_cast<int>(rng() % 5), 1};
    const auto less = [](const std::pair<int, int>& x, const std::pair<int, int>& y) {
      return x.first < y.first;
    };
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    std::vector<std::pair<int, int>> merged(a.size() + b.size());
    std::merge(a.begin(), a.end(), b.begin(), b.end(), merged.begin(), less);
    for (size_t d = 0; d <= merged.size(); ++d) {
      const auto from_a = std::count_if(merged.begin(), merged.begin() + static_cast<long>(d),
                                        [](const auto& x) { return x.second == 0; });
      EXPECT_EQ(detail::merge_split(a.data(), static_cast<int64_t>(a.size()), b.data(),
                                    static_cast<int64_t>(b.size()), static_cast<int64_t>(d), less),
                from_a)
          << "round " << round << ", d " << d;
    }
  }
}

TEST_F(Threads, ParallelRangesCoverEachIndexOnce) {
  for (const int threads : {1, 2, 3, 7}) {
    for (const int64_t n : {int64_t{0}, int64_t{10}, int64_t{4096}, int64_t{100001}}) {
      std::vector<int> hits(static_cast<size_t>(n), 0);
      detail::parallel_ranges(detail::Threads{threads}, n, [&](int64_t b, int64_t e) {
        EXPECT_LT(b, e);
        for (int64_t i = b; i < e; ++i) ++hits[static_cast<size_t>(i)];
      });
      EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), n) << n << ", " << threads;
    }
  }
}

}  // namespace
}  // namespace asperity
