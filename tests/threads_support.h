#pragma once
// For the thread-identity tests: they compare a run on one thread with a run on two, which
// proves nothing when the build has no OpenMP or the runtime will not give two threads.
// Such a test starts with
//   if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;

#include "asperity/core/threads.h"

namespace asperity::test_support {

inline constexpr const char* kNoTwoThreads =
    "needs OpenMP and two threads; a one-thread comparison would be vacuous";

inline bool two_threads_available() {
#ifdef ASPERITY_WITH_OPENMP
  set_thread_count(2);
  const bool two = thread_count() == 2;
  set_thread_count(0);
  return two;
#else
  return false;
#endif
}

}  // namespace asperity::test_support
