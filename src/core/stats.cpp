#include "asperity/core/stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace asperity {
namespace {

// The finite values, in input order.
std::vector<double> finite_values(std::span<const double> values) {
  std::vector<double> finite;
  finite.reserve(values.size());
  for (const double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  return finite;
}

// The percentiles `ps` (increasing) of the non-empty `finite` (reordered), interpolated
// between the two order statistics around each position as in a sorted copy. Selection
// (nth_element) finds each statistic in linear time; each one leaves the larger values
// after it, so the next is selected among those only. A sort would give the same numbers:
// the k-th smallest value is one number whatever the order of equal values (+0 and -0 may
// swap, and no interpolation between zeros gives -0 either way).
template <size_t N>
std::array<double, N> percentiles_of(std::vector<double>& finite, const std::array<double, N>& ps) {
  const size_t n = finite.size();
  size_t placed = 0;  // finite[0, placed) hold the smallest values, in order
  const auto statistic = [&](size_t k) {
    if (k >= placed) {
      std::nth_element(finite.begin() + static_cast<std::ptrdiff_t>(placed),
                       finite.begin() + static_cast<std::ptrdiff_t>(k), finite.end());
      placed = k + 1;
    }
    return finite[k];
  };
  std::array<double, N> out{};
  for (size_t q = 0; q < N; ++q) {
    const double pos = std::clamp(ps[q], 0.0, 100.0) / 100.0 * static_cast<double>(n - 1);
    const auto i = static_cast<size_t>(std::floor(pos));
    const size_t j = std::min(i + 1, n - 1);
    const double f = pos - static_cast<double>(i);
    const double low = statistic(i), high = statistic(j);
    out[q] = low + f * (high - low);
  }
  return out;
}

}  // namespace

double percentile(std::span<const double> values, double p) {
  std::vector<double> finite = finite_values(values);
  return finite.empty() ? 0.0 : percentiles_of(finite, std::array{p})[0];
}

Summary summarize(std::span<const double> values) {
  Summary s;
  std::vector<double> finite = finite_values(values);
  s.non_finite = static_cast<int64_t>(values.size() - finite.size());
  if (finite.empty()) return s;
  const auto n = static_cast<double>(finite.size());
  s.count = static_cast<int64_t>(finite.size());
  s.min = s.max = finite.front();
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
  const std::array<double, 3> p = percentiles_of(finite, std::array{50.0, 90.0, 99.0});
  s.median = p[0];
  s.p90 = p[1];
  s.p99 = p[2];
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
