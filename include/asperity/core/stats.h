#pragma once
/// \file stats.h
/// \brief Order statistics and summaries of per-vertex scalar fields.

#include <span>

namespace asperity {

/// Value at percentile p in [0, 100] (linear interpolation between order statistics).
double percentile(std::span<const double> values, double p);

}  // namespace asperity
