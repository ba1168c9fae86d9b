// The option checks and the field table of run_batch() (runs/batch.h), shared by the CLI
// and the Python module: the ranges of `asperity batch`.

#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/runs/batch.h"

namespace asperity::runs {

void validate(const BatchOptions& o) {
  if (o.output_dir.empty()) throw InvalidInput("batch: no output folder");
  check_fields(o, "batch");  // the ranges of the field table below
  validate_threads(o.threads, "batch");
  if (o.roughness.auto_scale)
    throw InvalidInput("batch: auto_scale is not supported (give the scales)");
  for (size_t k = 0; k < o.scales.size(); ++k) {
    validate_scale(o.scales[k]);
    for (size_t i = 0; i < k; ++i)
      if (o.scales[i] == o.scales[k])
        throw InvalidInput("batch: the scale " + detail::format_number(o.scales[k]) +
                           " is given twice");
  }
  // The map options; their own scale is the scale only when `scales` is empty.
  RoughnessOptions r = o.roughness;
  if (!o.scales.empty()) r.scale = o.scales[0];
  validate(r);
}

std::span<const Field<BatchOptions>> option_fields(std::type_identity<BatchOptions>) {
  using O = BatchOptions;
  static const Field<O> table[] = {
      field<O, &O::jobs>({"jobs", "--jobs", "N", "", 1, kMaxBatchJobs,
                          "meshes computed at once; the cores are shared between them; outputs "
                          "do not depend on it"}),
  };
  return table;
}

}  // namespace asperity::runs
