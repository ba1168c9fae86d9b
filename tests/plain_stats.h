#pragma once
// Order statistics written plainly for the tests (a sort and an interpolation), so that the
// summaries a command writes are checked against values the test computes itself.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "asperity/io/mesh_io.h"

namespace asperity::test_support {

/// Percentile p in [0, 100] with linear interpolation between the order statistics at rank
/// p / 100 (n - 1) (the definition of asperity/core/stats.h).
inline double plain_percentile(std::vector<double> x, double p) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const double rank = p / 100 * static_cast<double>(x.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (rank - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

/// The values of the PLY vertex property `name`.
inline const std::vector<double>& field_values(const MeshWithFields& m, const std::string& name) {
  for (const VertexField& f : m.fields)
    if (f.name == name) return f.values;
  throw std::runtime_error("no field " + name);
}

}  // namespace asperity::test_support
