#include "asperity/applications/watermark_embed.h"

#include <chrono>
#include <cstdint>
#include <string>

#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"

namespace asperity {

EmbedRun embed_mark(const PreparedMesh& in, const RoughnessOptions& roughness,
                    const SegmentationOptions& segmentation, const WatermarkOptions& options,
                    Mark bits) {
  const TriMesh& mesh = in.mesh;
  EmbedRun run;
  const auto t0 = std::chrono::steady_clock::now();
  run.bits = bits;
  run.analysis = analyse_for_watermark(in, roughness, segmentation);
  run.strengths =
      region_strengths(run.analysis.segmentation, run.analysis.roughness.roughness, options);
  run.marked =
      TriMesh{embed_watermark(mesh, *run.analysis.basis, bits, run.strengths, options.key), mesh.F};
  run.seconds = seconds_since(t0);
  run.rms_displacement = rms_displacement(mesh.V, run.marked.V) / bounding_box(mesh).max_side();
  return run;
}

Json region_table(const Segmentation& seg, const SpectralBasis& basis,
                  const Eigen::VectorXd& strengths) {
  Json table;
  for (int32_t j = 0; j < strengths.size(); ++j)
    table.add(std::to_string(j), Json()
                                     .add("strength", strengths[j])
                                     .add("roughness", seg.region_roughness[j])
                                     .add("vertices", static_cast<int64_t>(seg.region_vertices[j]))
                                     .add("chip_rate", static_cast<int64_t>(basis.chip_rate(j))));
  return table;
}

Json embed_json(const EmbedRun& run, const WatermarkOptions& options, double msdm2) {
  const WatermarkAnalysis& a = run.analysis;
  return Json()
      .add("bits", mark_hex(run.bits))
      .add("key", std::to_string(options.key))
      .add("strength", options.strength)
      .add("adaptive", std::string(options.adaptive ? "true" : "false"))
      .add("regions", static_cast<int64_t>(a.segmentation.regions()))
      .add("vsa_regions", static_cast<int64_t>(a.segmentation.vsa_regions))
      .add("rms_displacement", run.rms_displacement)
      .add("msdm2", msdm2)
      .add("seconds", Json()
                          .add("roughness", a.seconds_roughness)
                          .add("segmentation", a.seconds_segmentation)
                          .add("eigen", a.seconds_basis)
                          .add("embed_total", run.seconds))
      .add("region", region_table(a.segmentation, *a.basis, run.strengths));
}

}  // namespace asperity
