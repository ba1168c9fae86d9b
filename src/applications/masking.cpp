#include "asperity/applications/masking.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "asperity/core/errors.h"
#include "core/random.h"

namespace asperity {

MaskNoiseResult mask_noise(const TriMesh& mesh, std::span<const double> roughness,
                           const MaskNoiseOptions& o) {
  const auto nv = mesh.V.rows();
  if (static_cast<Eigen::Index>(roughness.size()) != nv)
    throw InvalidInput("mask_noise: need one roughness value per vertex (" + std::to_string(nv) +
                       "), got " + std::to_string(roughness.size()));
  check_fields(o, "mask_noise");  // the ranges and names of the field table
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
