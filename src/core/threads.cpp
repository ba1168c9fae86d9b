#include "asperity/core/threads.h"

#include <string>

#include "asperity/core/errors.h"
#include "core/parallel.h"

namespace asperity {

void validate_threads(int threads, const char* what) {
  if (threads < 0 || threads > kMaxThreads)
    throw InvalidInput(std::string(what) + ": threads must be in [0, " +
                       std::to_string(kMaxThreads) + "] (0: the process setting), got " +
                       std::to_string(threads));
}

void set_thread_count(int threads) {
#ifdef ASPERITY_WITH_OPENMP
  static const int default_threads = omp_get_max_threads();
  // The default itself (OMP_NUM_THREADS may exceed kMaxThreads) can always be restored, so that
  // code that saves thread_count() and sets it back never fails.
  if (threads != default_threads) validate_threads(threads, "set_thread_count");
  omp_set_num_threads(threads > 0 ? threads : default_threads);
#else
  validate_threads(threads, "set_thread_count");
#endif
}

int thread_count() {
  return detail::thread_count();
}

}  // namespace asperity
