#pragma once
/// \file codec_json.h
/// \brief The JSON object of an encoding (`compress --json`), beside the codec's result: the
/// report's own members in report order; the caller adds what describes the run (paths,
/// timings, threads, version) around it with Json::merge.

#include "asperity/codec/codec.h"
#include "asperity/core/json.h"

namespace asperity {

/// Sizes (bytes, per part, bpv), the options, the errors (units of L, `bbox_side` L) and the
/// counts of what was dropped, cut and coded.
Json to_json(const CodecReport& report, const CodecOptions& options, double bbox_side);

}  // namespace asperity
