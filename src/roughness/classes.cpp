#include "asperity/roughness/classes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"

namespace asperity {

TwoClasses two_means(std::span<const double> values) {
  TwoClasses c;
  c.rough.assign(values.size(), 0);
  if (values.empty()) return c;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  c.smooth_centre = *lo;
  c.rough_centre = *hi;
  if (!(*hi > *lo)) return c;  // a single value: no rough class
  for (bool changed = true; changed && c.iterations < 1000;) {
    changed = false;
    ++c.iterations;
    double sum[2] = {0, 0};
    int64_t count[2] = {0, 0};
    for (size_t i = 0; i < values.size(); ++i) {
      const uint8_t label =
          std::abs(values[i] - c.rough_centre) < std::abs(values[i] - c.smooth_centre) ? 1 : 0;
      changed |= label != c.rough[i] || c.iterations == 1;
      c.rough[i] = label;
      sum[label] += values[i];
      ++count[label];
    }
    if (count[0]) c.smooth_centre = sum[0] / static_cast<double>(count[0]);
    if (count[1]) c.rough_centre = sum[1] / static_cast<double>(count[1]);
  }
  c.rough_count = std::count(c.rough.begin(), c.rough.end(), uint8_t{1});
  return c;
}

namespace {

// The sweeps over `adj`, whose vertex i is input vertex order[i] (an empty order: the input
// numbering). Only the number of rough neighbours of each vertex enters, an integer, so any
// numbering of the adjacency gives the same labels.
TwoClasses mrf_sweeps(const TriMesh& mesh, const Adjacency* given, std::span<const int32_t> order,
                      std::span<const double> values, const MrfOptions& options) {
  const auto n = static_cast<int32_t>(mesh.V.rows());
  if (static_cast<int64_t>(values.size()) != n)
    throw InvalidInput("mrf_two_classes: values must have one entry per vertex");
  if (!(options.beta >= 0 && options.beta <= 100))
    throw InvalidInput("mrf_two_classes: beta must be in [0, 100]");
  if (options.max_sweeps < 0 || options.max_sweeps > 10000 || !(options.tolerance >= 0))
    throw InvalidInput("mrf_two_classes: max_sweeps in [0, 10000], tolerance >= 0");

  TwoClasses c = two_means(values);
  c.iterations = 0;
  if (n == 0 || options.beta == 0) return c;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const double floor_sigma = std::max(1e-6 * (*hi - *lo), 1e-300);
  if (*hi == *lo) return c;
  Adjacency own;
  if (!given) own = build_adjacency(mesh);
  const Adjacency& adj = given ? *given : own;
  std::vector<int32_t> rank;  // input vertex -> its index in `adj`
  if (!order.empty()) {
    rank.resize(order.size());
    for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int32_t>(i);
  }

  double mu[2], sigma[2];
  auto estimate = [&] {
    double sum[2] = {0, 0}, sq[2] = {0, 0};
    int64_t count[2] = {0, 0};
    for (int32_t v = 0; v < n; ++v) {
      const int k = c.rough[static_cast<size_t>(v)];
      sum[k] += values[static_cast<size_t>(v)];
      ++count[k];
    }
    for (int k = 0; k < 2; ++k) mu[k] = count[k] ? sum[k] / static_cast<double>(count[k]) : 0;
    for (int32_t v = 0; v < n; ++v) {
      const int k = c.rough[static_cast<size_t>(v)];
      const double d = values[static_cast<size_t>(v)] - mu[k];
      sq[k] += d * d;
    }
    for (int k = 0; k < 2; ++k)
      sigma[k] =
          std::max(count[k] ? std::sqrt(sq[k] / static_cast<double>(count[k])) : 0.0, floor_sigma);
    return count[0] > 0 && count[1] > 0;
  };

  const auto limit = static_cast<int64_t>(options.tolerance * static_cast<double>(n));
  for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
    if (!estimate()) break;  // a class vanished: nothing left to regularise
    const double log_sigma[2] = {std::log(sigma[0]), std::log(sigma[1])};
    int64_t changed = 0;
    for (int32_t v = 0; v < n; ++v) {
      const double y = values[static_cast<size_t>(v)];
      int rough_neighbours = 0;
      const auto nb = adj.neighbors_of(rank.empty() ? v : rank[static_cast<size_t>(v)]);
      for (const int32_t w : nb)
        rough_neighbours += c.rough[static_cast<size_t>(rank.empty() ? w : order[w])];
      const int smooth_neighbours = static_cast<int>(nb.size()) - rough_neighbours;
      double energy[2];
      for (int k = 0; k < 2; ++k) {
        const double d = (y - mu[k]) / sigma[k];
        energy[k] = 0.5 * d * d + log_sigma[k] +
                    options.beta * (k == 1 ? smooth_neighbours : rough_neighbours);
      }
      // Ties keep the current label, so a converged field is a fixed point.
      const uint8_t old = c.rough[static_cast<size_t>(v)];
      const uint8_t best = energy[1] < energy[0] ? 1 : (energy[0] < energy[1] ? 0 : old);
      if (best != old) {
        c.rough[static_cast<size_t>(v)] = best;
        ++changed;
      }
    }
    c.iterations = sweep + 1;
    if (changed <= limit) break;
  }
  // Report the class statistics of the final labels; the rough class keeps the larger mean.
  estimate();
  if (mu[1] < mu[0]) {
    for (auto& r : c.rough) r = static_cast<uint8_t>(1 - r);
    std::swap(mu[0], mu[1]);
  }
  c.smooth_centre = mu[0];
  c.rough_centre = mu[1];
  c.rough_count = std::count(c.rough.begin(), c.rough.end(), uint8_t{1});
  return c;
}

}  // namespace

TwoClasses mrf_two_classes(const TriMesh& mesh, std::span<const double> values,
                           const MrfOptions& options) {
  return mrf_sweeps(mesh, nullptr, {}, values, options);
}

TwoClasses mrf_two_classes(const PreparedMesh& mesh, std::span<const double> values,
                           const MrfOptions& options) {
  return mrf_sweeps(mesh.mesh, &mesh.adjacency, mesh.order, values, options);
}

}  // namespace asperity
