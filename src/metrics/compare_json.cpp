#include "asperity/metrics/compare_json.h"

#include <cstdint>

namespace asperity {

Json to_json(const Comparison& c, const std::string& reference, const std::string& test) {
  const CompareOptions& o = c.options;
  const double L = c.bbox_side;
  Json parameters;
  switch (o.metric) {
    case MeshMetric::Msdm:
      parameters.add("curvature_radius", o.msdm.curvature_radius)
          .add("window_radius", o.msdm.window_radius)
          .add("sigma", o.msdm.sigma)
          .add("stabilisers", static_cast<int64_t>(o.msdm.stabilisers));
      break;
    case MeshMetric::Msdm2:
      parameters.add("scales", static_cast<int64_t>(o.msdm2.scales))
          .add("direction", msdm2_direction_name(o.msdm2.direction))
          .add("test_to_reference", c.test_to_reference)
          .add("reference_to_test", c.reference_to_test);
      break;
    case MeshMetric::Rms:
    case MeshMetric::Hausdorff:
      parameters.add("samples_per_vertex", o.distance.samples_per_vertex)
          .add("samples_reference", c.samples_reference)
          .add("samples_test", c.samples_test);
      break;
  }
  Json j;
  j.add("metric", mesh_metric_name(o.metric)).add("value", c.value);
  if (c.is_distance()) j.add("value_absolute", c.value * L).add("units", std::string("L"));
  j.add("reference", reference).add("test", test).add("bbox_side", L);
  if (c.is_distance())
    j.add("one_sided", Json()
                           .add("reference_to_test", c.reference_to_test)
                           .add("test_to_reference", c.test_to_reference));
  return j.add("parameters", parameters);
}

}  // namespace asperity
