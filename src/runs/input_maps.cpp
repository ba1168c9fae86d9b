#include "asperity/runs/input_maps.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "asperity/runs/roughness_maps.h"

namespace asperity::runs {

std::vector<std::string> read_path_list(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open the list '" + path + "'");
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty() && line[0] != '#') out.push_back(line);
  }
  return out;
}

InputMaps read_maps(const std::string& path, const RoughnessOptions& options,
                    const std::string& wanted) {
  MeshWithFields in = read_mesh_with_fields(path);
  InputMaps out;
  static_cast<PreparedMesh&>(out) = prepare_mesh(std::move(in.mesh));
  out.path = path;
  out.fields = std::move(in.fields);
  if (wanted.empty()) return out;
  for (VertexField& f : out.fields)
    if (f.name == wanted) return out;
  const std::vector<std::string> computable = roughness_field_names();
  if (std::find(computable.begin(), computable.end(), wanted) == computable.end()) {
    std::string have;
    for (const VertexField& f : out.fields) have += (have.empty() ? "" : ", ") + f.name;
    throw InvalidInput(
        path + ": no vertex property '" + wanted + "'" +
        (have.empty() ? std::string(" (the file has none)") : " (it has: " + have + ")"));
  }
  out.computed.push_back(compute_roughness(out, options));
  out.fields.clear();
  for (const ScalarField& f : roughness_fields(out.computed, true))
    if (f.name == wanted)
      out.fields.push_back({f.name, std::vector<double>(f.values.begin(), f.values.end()), f.unit,
                            out.computed[0].scale});
  return out;
}

void compute_maps(InputMaps& in, const RoughnessOptions& options,
                  const std::vector<double>& scales) {
  in.computed = compute_roughness(in, options, scales);
  in.fields.clear();
  for (const ScalarField& f : roughness_fields(in.computed, in.computed.size() == 1))
    if (f.name != "quality")
      in.fields.push_back({f.name, std::vector<double>(f.values.begin(), f.values.end()), f.unit});
}

}  // namespace asperity::runs
