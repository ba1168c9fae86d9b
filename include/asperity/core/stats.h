#pragma once
/// \file stats.h
/// \brief Order statistics and summaries of per-vertex scalar fields.

#include <cstdint>
#include <span>

namespace asperity {

// Non-finite values (NaN, +-inf) are left out of every statistic here, so that one of them
// neither poisons a summary (a NaN minimum, an inf mean) nor breaks the sort (NaN is not
// ordered); Summary::non_finite counts them.

/// Value at percentile p in [0, 100] of the finite values (linear interpolation between order
/// statistics); 0 when none is finite.
double percentile(std::span<const double> values, double p);

/// The summary of a field that every report prints: the CLI's JSON, `asperity batch`'s
/// tables, the Python module's `stats` and the experiments' tables read it from here.
/// Everything is over the finite values only.
struct Summary {
  int64_t count = 0;       ///< finite values summarized
  int64_t non_finite = 0;  ///< NaN and +-inf values left out
  double min = 0, max = 0;
  double mean = 0;    ///< summed in index order
  double median = 0;  ///< percentile 50, as percentile()
  double p90 = 0, p99 = 0;
  double zero_fraction = 0;  ///< fraction of values exactly 0
};

/// Summary of the finite `values` (all zero when none is); the percentiles by selection.
Summary summarize(std::span<const double> values);

/// Pearson's correlation coefficient r of two samples of the same length, summed in index
/// order. Where it is undefined (a constant sample) it is 1 when the samples are equal and 0
/// otherwise; 0 for empty or unequal lengths.
double pearson_correlation(std::span<const double> a, std::span<const double> b);

}  // namespace asperity
