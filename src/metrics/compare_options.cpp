// The option checks of compare_meshes() (metrics/compare.h) with the ranges of
// `asperity compare`, which checks --samples and --scales whatever the metric; the CLI and the
// Python module call it. (Each metric also checks the options it uses when it runs.)

#include <string>

#include "asperity/core/errors.h"
#include "asperity/metrics/compare.h"

namespace asperity {

void validate(const CompareOptions& o) {
  bool known = false;
  for (const auto& [name, metric] : mesh_metric_names()) known |= metric == o.metric;
  if (!known) throw InvalidInput("compare: unknown metric");
  if (!(o.distance.samples_per_vertex >= 0 && o.distance.samples_per_vertex <= 1000))
    throw InvalidInput("compare: samples per vertex must be in [0, 1000], got " +
                       detail::format_number(o.distance.samples_per_vertex));
  if (o.msdm2.scales < 1 || o.msdm2.scales > 10)
    throw InvalidInput("compare: msdm2 scales must be in [1, 10], got " +
                       std::to_string(o.msdm2.scales));
  known = false;
  for (const auto& [name, d] : msdm2_direction_names()) known |= d == o.msdm2.direction;
  if (!known) throw InvalidInput("compare: unknown msdm2 direction");
}

}  // namespace asperity
