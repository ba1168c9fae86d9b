#pragma once
/// \file threads.h
/// \brief Thread count of asperity's parallel loops (results do not depend on it).

namespace asperity {

/// Sets the number of threads (>= 1); 0 restores the default (all cores or OMP_NUM_THREADS).
void set_thread_count(int threads);

/// Threads a parallel loop will use now.
int thread_count();

}  // namespace asperity
