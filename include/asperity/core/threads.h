#pragma once
/// \file threads.h
/// \brief Thread count of asperity's parallel loops (results do not depend on it).

namespace asperity {

/// The largest thread count accepted anywhere (the CLI's --threads is in [1, kMaxThreads]):
/// far more threads than cores only costs memory, and OpenMP aborts the process, which no
/// caller can catch, when it cannot allocate them.
inline constexpr int kMaxThreads = 1024;

/// \throws InvalidInput "WHAT: threads must be in [0, 1024] (0: the process setting), got N"
/// unless 0 <= threads <= kMaxThreads. Every options struct with a thread count checks it so.
void validate_threads(int threads, const char* what);

/// Sets the number of threads (1 to kMaxThreads, or the default); 0 restores the default (all
/// cores or OMP_NUM_THREADS). \throws InvalidInput for any other count (nothing is changed).
void set_thread_count(int threads);

/// Threads a parallel loop will use now.
int thread_count();

}  // namespace asperity
