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

// The finite values, sorted.
std::vector<double> sorted_finite(std::span<const double> values) {
  std::vector<double> sorted;
  sorted.reserve(values.size());
  for (const double v : values)
    if (std::isfinite(v)) sorted.push_back(v);
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

}  // namespace

double percentile(std::span<const double> values, double p) {
  const std::vector<double> sorted = sorted_finite(values);
  return sorted.empty() ? 0.0 : percentile_of_sorted(sorted, p);
}

Summary summarize(std::span<const double> values) {
  Summary s;
  const std::vector<double> sorted = sorted_finite(values);
  s.non_finite = static_cast<int64_t>(values.size() - sorted.size());
  if (sorted.empty()) return s;
  const auto n = static_cast<double>(sorted.size());
  s.count = static_cast<int64_t>(sorted.size());
  s.min = s.max = sorted.front();
  double sum = 0;  // in index order
  int64_t zeros = 0;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    s.min = std::min(s.min, v);  // not sorted's ends: the same zero's sign as before
    s.max = std::max(s.max, v);
    sum += v;
    zeros += v == 0;
  }
  s.mean = sum / n;
  s.zero_fraction = static_cast<double>(zeros) / n;
  s.median = percentile_of_sorted(sorted, 50);
  s.p90 = percentile_of_sorted(sorted, 90);
  s.p99 = percentile_of_sorted(sorted, 99);
  return s;
}

double pearson_correlation(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size() || a.empty()) return 0;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (saa > 0 && sbb > 0) return sab / std::sqrt(saa * sbb);
  return std::equal(a.begin(), a.end(), b.begin()) ? 1.0 : 0.0;
}

}  // namespace asperity
