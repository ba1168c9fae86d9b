#include "asperity/codec/codec_json.h"

#include <cstdint>
#include <string>

namespace asperity {

Json to_json(const CodecReport& rep, const CodecOptions& o, double bbox_side) {
  Json j;
  j.add("vertices", rep.vertices)
      .add("faces", rep.faces)
      .add("bytes", rep.bytes)
      .add("bytes_connectivity", rep.bytes_connectivity)
      .add("bytes_geometry", rep.bytes_geometry)
      .add("bytes_side_info", rep.bytes_side_info)
      .add("bytes_header", rep.bytes_header)
      .add("bpv", rep.bits_per_vertex())
      .add("mode", mode_name(o.mode))
      .add("bits", static_cast<int64_t>(o.bits))
      .add("rough_bits", static_cast<int64_t>(o.rough_bits))
      .add("predictor", predictor_name(o.predictor))
      .add("scale", o.scale)
      .add("beta", o.mrf_beta)
      .add("masking_exponent", o.masking_exponent)
      .add("max_error", rep.max_error)
      .add("rms_error", rep.rms_error)
      .add("error_units", std::string("L"))
      .add("bbox_side", bbox_side)
      .add("coarse_vertices", rep.coarse_vertices)
      .add("input_vertices", rep.input_vertices)
      .add("input_faces", rep.input_faces)
      .add("referenced_vertices", rep.referenced_vertices)
      .add("dropped_vertices", rep.dropped_vertices)
      .add("dropped_faces", rep.dropped_faces)
      .add("cut_edges", rep.cut_edges)
      .add("split_vertices", rep.split_vertices)
      .add("components", rep.components)
      .add("boundary_loops", rep.boundary_loops);
  return j;
}

}  // namespace asperity
