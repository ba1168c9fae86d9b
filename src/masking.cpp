#include "asperity/masking.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "asperity/errors.h"
#include "detail/random.h"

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

MaskNoiseResult mask_noise(const TriMesh& mesh, std::span<const double> roughness,
                           const MaskNoiseOptions& o) {
  const auto nv = mesh.V.rows();
  if (static_cast<Eigen::Index>(roughness.size()) != nv)
    throw InvalidInput("mask_noise: need one roughness value per vertex (" + std::to_string(nv) +
                       "), got " + std::to_string(roughness.size()));
  if (!(o.rms > 0 && o.rms <= 0.1))
    throw InvalidInput("mask_noise: rms must be in (0, 0.1] (a fraction of L)");
  MaskNoiseResult r;
  r.classes = two_means(roughness);
  const uint8_t wanted = o.target == NoiseClass::Rough ? 1 : 0;
  for (const uint8_t label : r.classes.rough) r.noised_vertices += label == wanted;
  if (r.noised_vertices == 0)
    throw InvalidInput(std::string("mask_noise: the ") + (wanted ? "rough" : "smooth") +
                       " class is empty");

  const double L = bounding_box(mesh).max_side();
  Positions noise = Positions::Zero(nv, 3);
  detail::SplitMix64 rng{o.seed};
  double sum2 = 0;
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (r.classes.rough[v] != wanted) continue;
    for (int k = 0; k < 3; ++k) {
      noise(v, k) = rng.symmetric();
      sum2 += noise(v, k) * noise(v, k);
    }
  }
  // Scale the unit draws so that the RMS over all vertices is the target exactly.
  const double unit_rms = std::sqrt(sum2 / static_cast<double>(nv));
  if (!(unit_rms > 0)) throw InvalidInput("mask_noise: degenerate noise draw");
  const double scale = o.rms * L / unit_rms;
  r.V = mesh.V + scale * noise;
  r.amplitude = scale / L;
  double achieved2 = 0;
  for (Eigen::Index v = 0; v < nv; ++v) achieved2 += (r.V.row(v) - mesh.V.row(v)).squaredNorm();
  r.achieved_rms = std::sqrt(achieved2 / static_cast<double>(nv)) / L;
  return r;
}

}  // namespace asperity
