#pragma once
/// \file output_files.h
/// \brief Output files written together, in two phases: each is written and synced under a
/// unique temporary name beside its target, then commit() renames them all into place, and
/// if one rename fails puts back every target it already replaced; so a run that fails
/// half-way leaves exactly what was there before (the CLI's transaction over the outputs of
/// a command, each mesh of run_batch and its summaries). Also the folder of a run that
/// writes many.

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace asperity {

/// The outputs of one run. Refuses an output that is one of the inputs or another output
/// (the same file by path or by identity), a directory, or in a folder that does not exist.
/// Files not committed are removed when the object is destroyed, and on SIGTERM / SIGINT;
/// temporaries that a killed run of asperity left in the folder are removed by the next
/// (io/temporaries.h). Errors name the targets, never the temporaries.
class OutputFiles {
 public:
  explicit OutputFiles(std::vector<std::string> inputs) : inputs_(std::move(inputs)) {}
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  /// Registers `path` and returns the temporary path to write it to, created empty
  /// ("DIR/.NAME.asperity-PID-XXXXXX.EXT", unique even for the same target twice in one
  /// process; writers that choose the format by the extension see it). Write it with the
  /// library's writers, which sync it. \throws InvalidInput, IoError.
  std::string add(const std::string& path);
  /// add() for an optional output (--json FILE): nullopt when it is not asked for.
  std::optional<std::string> add(const std::optional<std::string>& path);
  /// Renames every temporary file to its target, in the order of add(), each existing target
  /// kept under a second name until all are in place. \throws IoError, naming the target,
  /// when an output was not written or a target cannot be replaced (a folder there, no
  /// permission); every target is then as it was before.
  void commit();

 private:
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, std::string>> files_;  // (temporary, final)
  bool committed_ = false;
};

/// The output folder of a run that writes many files (the experiments): created when missing
/// and removed again, if still empty, when the run fails, so that a failed run leaves
/// nothing. Declare it before the OutputFiles of its files, so that their temporary files
/// are gone when it is destroyed, and keep() it once they are committed.
class OutputDir {
 public:
  /// \throws InvalidInput when `path` exists and is not a folder, IoError when it cannot be
  /// created.
  explicit OutputDir(const std::string& path);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  std::string file(const std::string& name) const;  ///< "PATH/NAME"
  void keep() { kept_ = true; }

 private:
  std::string path_;
  bool created_ = false, kept_ = false;
};

}  // namespace asperity
