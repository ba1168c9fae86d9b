#include "asperity/applications/masking_json.h"

#include <cstdint>
#include <string>

namespace asperity {

Json to_json(const MaskNoiseResult& m, const MaskNoiseOptions& o, const Roughness& r,
             const RoughnessOptions& ro) {
  const auto& c = m.classes;
  const auto vertices = static_cast<int64_t>(m.V.rows());
  Json j;
  j.add("on", std::string(o.target == NoiseClass::Rough ? "rough" : "smooth"))
      .add("rms", o.rms)
      .add("achieved_rms", m.achieved_rms)
      .add("amplitude", m.amplitude)
      .add("seed", static_cast<int64_t>(o.seed))
      .add("scale", r.scale)
      .add("radius_rule", std::string(roughness_radius_rule_name(ro.radius_rule)))
      .add("curvature_radius", r.curvature_radius)
      .add("vertices", vertices)
      .add("noised_vertices", m.noised_vertices)
      .add("classes", Json()
                          .add("rough", c.rough_count)
                          .add("smooth", vertices - c.rough_count)
                          .add("rough_centre", c.rough_centre)
                          .add("smooth_centre", c.smooth_centre));
  return j;
}

}  // namespace asperity
