#pragma once
/// \file report.h
/// \brief What every experiment shares: its inputs (read meshes with their names), progress
/// and warning hooks, and the text of its report (report.md, results.json, SVG charts),
/// returned as named files that the caller writes into one folder.
///
/// Each experiment (masking.h, simplification.h, estimators.h, watermark.h, compression.h)
/// is a function `XResult run_x_experiment(inputs, XOptions, hooks)` returning plain data,
/// and a function `Report x_report(const XResult&)` turning it into the files of the report.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "asperity/core/json.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/io/output_files.h"
#include "asperity/roughness/roughness.h"
#include "asperity/runs/roughness_maps.h"

namespace asperity::experiments {

/// One mesh of an experiment: the mesh prepared once (its path, the checked mesh, its
/// report, box and adjacency), which the experiment hands to the entry points that accept a
/// PreparedMesh, and the name its tables and files use. The meshes an experiment derives
/// (noisy, simplified, attacked, decoded) are prepared, or analysed, on their own.
struct ExperimentInput : PreparedMesh {
  std::string name;  ///< see mesh_names()
};

/// prepare_mesh(mesh) with `path` and `name` (an input built in memory).
/// \throws InvalidInput as prepare_mesh.
ExperimentInput experiment_input(TriMesh mesh, std::string path, std::string name);

/// Callbacks of a long run; each may be empty.
struct ExperimentHooks {
  /// Stage of the run ("masking: roughness of bimba") and fraction done, in [0, 1).
  std::function<void(const std::string& stage, double fraction)> progress;
  /// A roughness map was computed on `what` (a mesh name, or "NAME at LEVEL"); the caller
  /// may warn about Roughness::windows_below_ring.
  std::function<void(const std::string& what, const Roughness& roughness)> roughness;
  /// Something went wrong but the run goes on (a failed codec variant).
  std::function<void(const std::string& message)> warning;
};

/// One file of a report: its name inside the output folder, and its contents.
struct ReportFile {
  std::string name;
  std::string text;
};
using Report = std::vector<ReportFile>;

/// The output folder of one experiment run and its files, committed together: the folder is
/// created at once (and removed again unless commit() runs), report.md and results.json are
/// registered first so that a bad output path fails before any work, and no file may be one
/// of `inputs`.
class ReportFolder {
 public:
  /// \throws InvalidInput, IoError (OutputDir, OutputFiles).
  ReportFolder(const std::string& path, const std::vector<std::string>& inputs);
  /// The temporary path to write the folder's file `name` to (the same path for one name).
  std::string file(const std::string& name);
  /// Writes `report`'s files, renames every file into place and keeps the folder.
  void commit(const Report& report);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  OutputDir dir_;  // before outputs_: the temporary files are removed first
  OutputFiles outputs_;
  std::map<std::string, std::string> tmp_;
};

/// Mesh names for tables and file names, as a batch names its outputs (runs/roughness_maps.h).
using runs::mesh_names;

/// A Markdown table row "| a | b |\n" and a header "| a | b |\n|---|---|\n".
std::string markdown_row(const std::vector<std::string>& cells);
std::string markdown_header(const std::vector<std::string>& cells);

/// The report of an experiment: report.md, results.json (`results` closed by the run time
/// `seconds` as "total_s" and the library version as "version"), then the charts.
Report make_report(const std::string& markdown, Json results, double seconds, Report charts = {});

/// Comma-separated numbers ("%.4g" each), for help texts: {0.001, 0.002} -> "0.001,0.002".
std::string number_list_text(const std::vector<double>& values);

}  // namespace asperity::experiments
