#include "asperity/roughness/roughness_json.h"

#include <string>
#include <string_view>

#include "asperity/core/stats.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/option_fields.h"

namespace asperity {
Json roughness_parameters(const RoughnessOptions& o) {
  // Every field of the table (roughness/option_fields.h) under its JSON key; "smoothing.x"
  // and "proxy.x" nested in their objects.
  Json top, smoothing, proxy;
  top.add("method", std::string("lavoue2009"));
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
    const std::string_view full = f.json_key();
    const size_t dot = full.find('.');
    Json& into = dot == std::string_view::npos    ? top
                 : full.substr(0, dot) == "proxy" ? proxy
                                                  : smoothing;
    const std::string key(dot == std::string_view::npos ? full : full.substr(dot + 1));
    switch (f.type) {
      case FieldType::Flag:
        into.add_bool(key, f.number(o) != 0);
        break;
      case FieldType::Integer:
        into.add(key, static_cast<int64_t>(f.number(o)));
        break;
      case FieldType::Real:
        into.add(key, f.number(o));
        break;
      // An invalid value must not read past the name table.
      case FieldType::Choice:
        into.add(key, f.named(o) ? f.show(o) : std::string("invalid"));
    }
  }
  return top.add("smoothing", smoothing).add("proxy", proxy);
}

Json to_json(const RoughnessTimings& t, RoughnessPath path) {
  Json j;
  j.add("curvature", t.curvature).add("smoothing", t.smoothing).add("windows", t.windows);
  if (path == RoughnessPath::Proxy)
    j.add("proxy_build", t.proxy_build).add("proxy_transfer", t.proxy_transfer);
  return j.add("total", t.total);
}

Json to_json(const Roughness& r) {
  Json j;
  j.add("scale", r.scale)
      .add("scale_absolute", r.scale * r.bbox_side)
      .add_bool("scale_auto", r.scale_auto);
  // The path that ran ("exact", also when the proxy path fell back to it, or "proxy").
  j.add("path", std::string(roughness_path_name(r.path)));
  if (r.path == RoughnessPath::Proxy) j.add("proxy_vertices", r.proxy_vertices);
  j.add("curvature_radius", r.curvature_radius)
      .add("mean_edge", r.mean_edge)
      .add_bool("windows_below_ring", r.windows_below_ring)
      .add("summary", to_json(summarize(span_of(r.roughness))))
      .add("smoothing", Json()
                            .add("flipped_faces_fraction", r.flipped_faces_fraction)
                            .add("max_displacement", r.max_displacement));
  return j;
}

}  // namespace asperity
