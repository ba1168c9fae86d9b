#pragma once
/// \file timing.h
/// \brief What the reports say of a run: elapsed wall-clock time, CPU time and peak memory.

#include <chrono>
#include <cstdint>

namespace asperity {

/// Seconds of wall-clock time since `t0` (steady clock): the `timings_s` of results and
/// JSON reports.
double seconds_since(std::chrono::steady_clock::time_point t0);

/// CPU time of this process so far (user + system, every thread), seconds: the benchmarks
/// report it beside the wall time.
double cpu_seconds();

/// Peak resident set size of this process so far, bytes (getrusage's ru_maxrss).
int64_t peak_rss_bytes();

}  // namespace asperity
