#pragma once
/// \file result_json.h
/// \brief The JSON objects of the library's results that the command-line reports print
/// (`asperity roughness --json`, `compress --json`, ...). They live in this layer because it
/// is the lowest one that sees both the result types and io's Json. Each holds the result's
/// own members in report order; the caller adds what describes the run (paths, timings,
/// threads, version) around it with Json::merge.

#include <Eigen/Core>
#include <string>

#include "asperity/applications/masking.h"
#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/codec/codec.h"
#include "asperity/io/json.h"
#include "asperity/metrics/compare.h"
#include "asperity/roughness/roughness.h"

namespace asperity::experiments {

/// scale and scale_absolute (the eps used, Roughness::scale; `bbox_side` L), scale_auto = 1
/// when it was chosen by --scale auto (absent otherwise), curvature_radius, radius_rule, mean_edge,
/// smoothing_variant, "roughness" (summary of the map), "smoothing" (fold-over, largest
/// displacement).
Json to_json(const Roughness& roughness, const RoughnessOptions& options, double bbox_side);

/// The "parameters" block of a roughness result: "method": "lavoue2009" and every option of
/// for_each_roughness_option() (roughness/option_fields.h) under its name, nested ones as
/// "smoothing": {...} and "proxy": {...}; enums by their names, booleans as true/false.
Json roughness_parameters(const RoughnessOptions& options);

/// Sizes (bytes, per part, bpv), the options, the errors (units of L, `bbox_side` L) and the
/// counts of what was dropped, cut and coded.
Json to_json(const CodecReport& report, const CodecOptions& options, double bbox_side);

/// on, rms, achieved_rms, amplitude, seed, scale, radius_rule, curvature_radius (of the
/// roughness map the classes come from), vertices, noised_vertices and the two classes.
Json to_json(const MaskNoiseResult& result, const MaskNoiseOptions& options,
             const Roughness& roughness, const RoughnessOptions& roughness_options);

/// One object per region "j": its watermark strength, mean roughness, vertices and chip rate.
Json region_table(const Segmentation& segmentation, const SpectralBasis& basis,
                  const Eigen::VectorXd& strengths);

/// metric, value, value_absolute and units (distances only), reference and test (the paths
/// given), bbox_side, one_sided (distances only: reference_to_test, test_to_reference) and
/// the metric's parameters (`asperity compare --json` without its timings).
Json to_json(const Comparison& comparison, const std::string& reference, const std::string& test);

}  // namespace asperity::experiments
