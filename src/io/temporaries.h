#pragma once
/// \file temporaries.h
/// \brief The temporary files of the writers (AtomicFile) and of the output transaction
/// (OutputFiles): one naming, unique names, removal on SIGTERM / SIGINT, and removal of the
/// ones a killed run left behind.
///
/// Every temporary is "DIR/.NAME.asperity-PID-XXXXXX[SUFFIX]" beside its target NAME, created
/// with O_EXCL (mkostemps), so two writers of the same target in one process never share a
/// name. While it exists its path sits in a fixed table that a SIGTERM / SIGINT handler reads
/// without allocating or locking: it unlinks every listed file, restores the default action
/// and raises the signal again. The handler is installed with the first temporary, and only
/// for a signal whose action is still the default (a host such as Python keeps its own).

#include <string>
#include <string_view>

namespace asperity::detail {

/// A created temporary: an open descriptor (O_WRONLY | O_CLOEXEC) and its path.
struct Temporary {
  int fd = -1;
  std::string path;
};

/// Creates a temporary beside `target`, listed for removal on SIGTERM / SIGINT (the caller
/// calls forget_temporary() once it is renamed or removed). Before the first one in a folder,
/// removes that folder's stale temporaries (remove_stale_temporaries). \throws IoError naming
/// `target` (never the temporary).
Temporary create_temporary(const std::string& target, std::string_view suffix = {});

/// Takes `path` off the signal handler's list (no-op when absent).
void forget_temporary(const std::string& path);

/// Removes the temporaries of asperity's naming in `dir` (also the names of earlier versions,
/// ".NAME.asperity-PID.EXT" and their ".tmp-XXXXXX" writers' files) whose owner process is
/// gone: regular files only, never one of a live process (this one included). Returns how
/// many were removed. Called once per folder and process by create_temporary().
int remove_stale_temporaries(const std::string& dir);

/// While an object lives, SIGTERM / SIGINT are held back: the handler notes the signal and
/// returns, and the last such object to end acts on it. The rename phase of a transaction
/// runs under one, so that a signal never leaves it half done.
class DeferSignals {
 public:
  DeferSignals();
  ~DeferSignals();
  DeferSignals(const DeferSignals&) = delete;
  DeferSignals& operator=(const DeferSignals&) = delete;
};

/// Transaction temporaries (OutputFiles::add): the target a temporary stands for, so that a
/// writer opening it writes into it directly and names the target in its errors. Empty when
/// `temp` is not one.
void register_output(const std::string& temp, const std::string& target);
void unregister_output(const std::string& temp);
std::string output_target(const std::string& temp);
/// A writer finished the transaction temporary `temp` (flushed, synced and closed).
void mark_output_written(const std::string& temp);
bool output_written(const std::string& temp);

}  // namespace asperity::detail
