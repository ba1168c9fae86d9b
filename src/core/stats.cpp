#include "asperity/core/stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace asperity {
namespace {

double percentile_of_sorted(const std::vector<double>& sorted, double p) {
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, sorted.size() - 1);
  const double f = pos - static_cast<double>(i);
  return sorted[i] + f * (sorted[j] - sorted[i]);
}

}  // namespace

double percentile(std::span<const double> values, double p) {
  if (values.empty()) return 0.0;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  return percentile_of_sorted(sorted, p);
}

Summary summarize(std::span<const double> values) {
  Summary s;
  if (values.empty()) return s;
  const auto n = static_cast<double>(values.size());
  s.count = static_cast<int64_t>(values.size());
  s.min = s.max = values[0];
  double sum = 0;
  int64_t zeros = 0;
  for (const double v : values) {
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
    sum += v;
    zeros += v == 0;
  }
  s.mean = sum / n;
  s.zero_fraction = static_cast<double>(zeros) / n;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.median = percentile_of_sorted(sorted, 50);
  s.p90 = percentile_of_sorted(sorted, 90);
  s.p99 = percentile_of_sorted(sorted, 99);
  return s;
}

}  // namespace asperity
