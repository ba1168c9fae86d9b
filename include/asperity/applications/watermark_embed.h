#pragma once
/// \file watermark_embed.h
/// \brief `asperity watermark embed` as one call: the analysis of the original, the embedding
/// and the report of the run (RMS displacement, MSDM2 against the original, the region table).

#include <Eigen/Core>

#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/json.h"
#include "asperity/core/mesh.h"

namespace asperity {

struct EmbedRun {
  TriMesh marked;
  Mark bits = 0;
  WatermarkAnalysis analysis;
  Eigen::VectorXd strengths;    ///< alpha_j per region
  double rms_displacement = 0;  ///< fraction of L
  double seconds = 0;           ///< analysis + embedding
};

/// Analyses the prepared mesh (analyse_for_watermark, no second box or adjacency of it) and
/// embeds `bits` with `options`.
EmbedRun embed_mark(const PreparedMesh& mesh, const RoughnessOptions& roughness,
                    const SegmentationOptions& segmentation, const WatermarkOptions& options,
                    Mark bits);

/// One object per region "j": its watermark strength, mean roughness, vertices and chip rate.
Json region_table(const Segmentation& segmentation, const SpectralBasis& basis,
                  const Eigen::VectorXd& strengths);

/// The JSON of an embedding: bits, key, strength, regions, RMS displacement, `msdm2` (the
/// symmetric MSDM2 of the marked mesh against the original: the caller computes it, the
/// metrics being a layer beside this one), timings and the region table.
Json embed_json(const EmbedRun& run, const WatermarkOptions& options, double msdm2);

}  // namespace asperity
