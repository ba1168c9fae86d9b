#pragma once
/// \file batch.h
/// \brief The roughness maps of many meshes into one folder (`asperity batch`): one PLY and
/// one JSON per mesh, a summary table of all of them, failures recorded without stopping the
/// run, and resumption of a run that was killed.
///
/// For every input, DIR/NAME.ply (as `asperity roughness` writes it: float `roughness` and
/// `quality`, viridis colours; with several scales one field roughness_EPS per scale, and
/// `quality` and the colours follow the first) and DIR/NAME.json (its run record,
/// run_record.h, as `asperity roughness --json` writes it), NAME from mesh_names()
/// (roughness_maps.h). Both files of a mesh are committed together
/// (OutputFiles); then its record DIR/.asperity-batch/NAME (the fingerprint of everything
/// that changes the outputs, its summary row and line) is written, so a later run with the
/// same options and input skips it, and a kill before the record makes the next run redo it.
/// The fingerprint hashes every field of the table of RoughnessOptions (the JSON's
/// "parameters", roughness/option_fields.h), the scales, the asperity version, and the input:
/// its path, size and the FNV-1a hash of its bytes (a changed or replaced file is redone). Last,
/// DIR/summary.csv and DIR/summary.jsonl list every mesh in input order; a line of
/// summary.jsonl is {"name": NAME, "status": ..., then the run record's members, "seconds"}
/// ({"name", "status": "failed", "input": {"path"}, "error"} for a failure).

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "asperity/core/fields.h"
#include "asperity/roughness/roughness.h"

namespace asperity::runs {

/// The most meshes computed at once (`asperity batch --jobs`): each job is a thread.
inline constexpr int kMaxBatchJobs = 256;

struct BatchOptions {
  /// The output folder (required); created with its parents when missing.
  std::string output_dir;
  /// The options of every map (defaults of RoughnessOptions). `auto_scale` is refused (the
  /// field names carry the scale); `scale` is the scale when `scales` is empty.
  RoughnessOptions roughness = {};
  /// Scales eps, fractions of L, each in [kMinScale, kMaxScale] and distinct, in the order of the
  /// fields and summary columns. Default empty: {roughness.scale}.
  std::vector<double> scales = {};
  /// Meshes computed at once, in [1, kMaxBatchJobs]. Default 1. The threads are shared between them
  /// (max(1, threads / jobs) each); the outputs do not depend on it.
  int jobs = 1;
  /// Threads in all, in [0, kMaxThreads]; 0 (default) = the calling thread's thread_count(). The
  /// calling thread's thread count is restored on return.
  int threads = 0;
};

enum class BatchStatus {
  Ok,       ///< computed by this run
  Skipped,  ///< done by an earlier run with the same options (its record and outputs exist)
  Failed,   ///< `error` says why; the other meshes went on
};
/// "ok", "skipped" or "failed" (the summaries' status column).
std::string_view batch_status_name(BatchStatus status);

/// The summary of one scale's map.
struct BatchScale {
  double scale = 0;                   ///< eps, fraction of L
  double max = 0, mean = 0, p99 = 0;  ///< of R(v), 1/L (core/stats.h summarize)
};

struct BatchMesh {
  std::string input;
  std::string name;  ///< NAME of the outputs (mesh_names())
  BatchStatus status = BatchStatus::Failed;
  std::string error;   ///< Failed: the exception's message ("out of memory" for bad_alloc)
  double seconds = 0;  ///< Ok: read, maps and writes of this mesh
  int64_t vertices = 0, faces = 0;  ///< Ok and Skipped
  std::vector<BatchScale> scales;   ///< Ok and Skipped, one per scale
  /// Ok and Skipped: the mesh's row of summary.csv and line of summary.jsonl as its record
  /// holds them (status "ok", no seconds); write_batch_summaries() writes them.
  std::string summary_row, summary_line;
};

struct BatchResult {
  std::vector<BatchMesh> meshes;  ///< in input order
  std::string summary_csv;        ///< path of DIR/summary.csv
  int failed() const;             ///< meshes with status Failed
};

struct BatchHooks {
  /// A mesh is done (any status): `done` meshes of `total` so far. Called from the worker
  /// that ran it, one call at a time.
  std::function<void(const BatchMesh& mesh, size_t done, size_t total)> finished;
};

/// Every option with the ranges of `asperity batch` (the CLI and the Python module call it
/// before run_batch()): an output folder, jobs in [1, kMaxBatchJobs], threads in
/// [0, kMaxThreads], no auto_scale, each scale by validate_scale() and distinct, and the map
/// options by validate(RoughnessOptions). \throws InvalidInput naming the option.
void validate(const BatchOptions& options);

/// Runs the batch over `inputs` (mesh files, any format read_mesh reads).
/// \throws InvalidInput for invalid options (no input, no output folder, a scale outside
/// (0, 0.25] or repeated, jobs < 1, auto_scale), IoError when the folder cannot be created
/// or a summary cannot be written. A mesh that fails is recorded in the result, not thrown.
BatchResult run_batch(const std::vector<std::string>& inputs, const BatchOptions& options,
                      const BatchHooks& hooks = {});

/// The step of run_batch() for one mesh, for running the meshes of a batch elsewhere
/// (asperity.dask_batch runs it on its workers): skipped when its record matches, otherwise
/// computed, its two outputs committed and its record written, as above; `name` is its NAME
/// (mesh_names() of all the inputs). `options.threads` > 0 is this call's thread count
/// (restored on return); `jobs` is not used. A failure of the mesh is a Failed result, not
/// an exception. \throws InvalidInput for invalid options, IoError when the folder cannot be
/// created.
BatchMesh run_batch_mesh(const std::string& input, const std::string& name,
                         const BatchOptions& options);

/// Writes DIR/summary.csv and DIR/summary.jsonl of `meshes` (results of run_batch_mesh() with
/// the same options, in input order) as run_batch() does; returns the path of summary.csv.
/// \throws InvalidInput for invalid options or a summary row that is not a batch's, IoError.
std::string write_batch_summaries(const BatchOptions& options,
                                  const std::vector<BatchMesh>& meshes);

/// The field table of BatchOptions' own options (core/fields.h; the roughness options are
/// RoughnessOptions' table).
std::span<const Field<BatchOptions>> option_fields(std::type_identity<BatchOptions>);

}  // namespace asperity::runs
