#include "asperity/core/threads.h"

#include "core/parallel.h"

namespace asperity {

void set_thread_count(int threads) {
#ifdef ASPERITY_WITH_OPENMP
  static const int default_threads = omp_get_max_threads();
  omp_set_num_threads(threads > 0 ? threads : default_threads);
#else
  (void)threads;
#endif
}

int thread_count() {
  return detail::thread_count();
}

}  // namespace asperity
