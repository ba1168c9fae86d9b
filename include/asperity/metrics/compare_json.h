#pragma once
/// \file compare_json.h
/// \brief The JSON object of a comparison (`compare --json` without its timings), beside
/// `Comparison`; the caller adds what describes the run around it with Json::merge.

#include <string>

#include "asperity/core/json.h"
#include "asperity/metrics/compare.h"

namespace asperity {

/// metric, value, value_absolute and units (distances only), reference and test (the paths
/// given), bbox_side, one_sided (distances only: reference_to_test, test_to_reference) and
/// the metric's parameters (`asperity compare --json` without its timings).
Json to_json(const Comparison& comparison, const std::string& reference, const std::string& test);

}  // namespace asperity
