#include "asperity/experiments/report.h"

#include <utility>

#include "asperity/io/mesh_io.h"
#include "experiments/format.h"

namespace asperity::experiments {

ExperimentInput experiment_input(TriMesh mesh, std::string path, std::string name) {
  ExperimentInput in{prepare_mesh(std::move(mesh)), std::move(name)};
  in.path = std::move(path);
  return in;
}

std::string markdown_row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const auto& c : cells) out += " " + c + " |";
  return out + "\n";
}

std::string markdown_header(const std::vector<std::string>& cells) {
  std::string rule = "|";
  for (size_t k = 0; k < cells.size(); ++k) rule += "---|";
  return markdown_row(cells) + rule + "\n";
}

ReportFolder::ReportFolder(const std::string& path, const std::vector<std::string>& inputs)
    : path_(path), dir_(path), outputs_(inputs) {
  for (const char* name : {"report.md", "results.json"}) file(name);
}

std::string ReportFolder::file(const std::string& name) {
  auto it = tmp_.find(name);
  if (it == tmp_.end()) it = tmp_.emplace(name, outputs_.add(dir_.file(name))).first;
  return it->second;
}

void ReportFolder::commit(const Report& report) {
  for (const ReportFile& f : report) write_text_file(file(f.name), f.text);
  outputs_.commit();
  dir_.keep();
}

Report make_report(const std::string& markdown, Json results, double seconds, Report charts) {
  results.add("total_s", seconds).add("version", std::string(ASPERITY_VERSION));
  charts.insert(charts.begin(), {{"report.md", markdown}, {"results.json", results.str() + "\n"}});
  return charts;
}

std::string number_list_text(const std::vector<double>& values) {
  std::string out;
  for (const double v : values) {
    if (!out.empty()) out += ',';
    out += fmt(v);
  }
  return out;
}

}  // namespace asperity::experiments
