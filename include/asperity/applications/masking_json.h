#pragma once
/// \file masking_json.h
/// \brief The JSON object of a masking noise (`mask-noise --json`), beside `MaskNoiseResult`;
/// the caller adds what describes the run around it with Json::merge.

#include "asperity/applications/masking.h"
#include "asperity/core/json.h"
#include "asperity/roughness/roughness.h"

namespace asperity {

/// on, rms, achieved_rms, amplitude, seed, scale, radius_rule, curvature_radius (of the
/// roughness map the classes come from), vertices, noised_vertices and the two classes.
Json to_json(const MaskNoiseResult& result, const MaskNoiseOptions& options,
             const Roughness& roughness, const RoughnessOptions& roughness_options);

}  // namespace asperity
