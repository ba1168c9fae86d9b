#pragma once
/// \file roughness_json.h
/// \brief The JSON of a roughness map, beside the result it describes: a Roughness records
/// its options, eps, rho and L, so these need nothing else. The run record
/// (runs/run_record.h) is made of them; docs/run-record.md is the schema.

#include "asperity/core/json.h"
#include "asperity/roughness/roughness.h"

namespace asperity {

/// The "parameters" block: "method": "lavoue2009" and every field of the table of
/// RoughnessOptions (roughness/option_fields.h) under its JSON key, "smoothing.x" and
/// "proxy.x" as "smoothing": {...} and "proxy": {...}; enums by their names, booleans as
/// true/false.
Json roughness_parameters(const RoughnessOptions& options);

/// One map: scale (eps used, fraction of L), scale_absolute (eps L), scale_auto, path (the
/// path that ran) and on the proxy path proxy_vertices, curvature_radius (rho, fraction of
/// L), mean_edge, windows_below_ring, "summary" (core/stats.h summarize of R, 1/L) and
/// "smoothing" (flipped_faces_fraction, max_displacement). What it computed, not what it cost:
/// the timings are to_json(roughness.timings, roughness.path).
Json to_json(const Roughness& roughness);

/// curvature, smoothing, windows, on the proxy path proxy_build and proxy_transfer, and
/// total (seconds).
Json to_json(const RoughnessTimings& timings, RoughnessPath path);

}  // namespace asperity
