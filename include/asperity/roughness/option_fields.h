#pragma once
/// \file option_fields.h
/// \brief The field tables of RoughnessOptions and CurvatureOptions, and the one reader of the
/// roughness options of every door. The table of RoughnessOptions is the one description of
/// every member that can change a map: the CLI's options and --help, Python's keywords, the
/// JSON "parameters" block (by each field's json_key(): "smoothing.lambda", "proxy.edge",
/// ...) and the batch/Dask resume fingerprint come from it, so a new option is described once
/// and changes them all. option_fields.cpp names every member of the structs in a structured
/// binding, so adding a member stops it from compiling until the member is placed (as a
/// field, or as one that cannot change a map).

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "asperity/core/fields.h"
#include "asperity/roughness/roughness.h"

namespace asperity {

/// The field table of RoughnessOptions (core/fields.h): every option of the Lavoue 2009
/// pipeline with its CLI spelling, Python keyword, unit, range and help; the CLI's roughness
/// options, Python's keywords, the JSON "parameters", the batch fingerprint and the README
/// table come from it. Fields with an empty `option` (auto_scale, shared_windows,
/// proxy_detail, proxy_centroids) are the library's only; auto_scale is set by scale "auto".
std::span<const Field<RoughnessOptions>> option_fields(std::type_identity<RoughnessOptions>);
/// The field table of CurvatureOptions (asperity curvature, Python curvature()).
std::span<const Field<CurvatureOptions>> option_fields(std::type_identity<CurvatureOptions>);

/// The text of a field as a door received it, or nullopt when the door did not (a CLI option,
/// a Python keyword left at None).
using FieldValue = std::function<std::optional<std::string>(const Field<RoughnessOptions>&)>;

/// The roughness options of a request, one reader for every door (CLI, Python, batch, Dask):
/// each field `value` gives is set and range-checked (`what(field)` names it in errors:
/// "option --scale", "scale"); "scale" may be "auto" (auto_scale); the radius rule is
/// resolve_radius_rule() of the rule and whether a curvature radius was given (a radius alone
/// means fixed); a proxy_* field given without path proxy is refused. Fields not in `accepted`
/// (when it is not empty) are left at their defaults. \throws InvalidInput.
RoughnessOptions read_roughness_options(
    const FieldValue& value, const std::function<std::string(const Field<RoughnessOptions>&)>& what,
    std::span<const std::string_view> accepted = {});

}  // namespace asperity
