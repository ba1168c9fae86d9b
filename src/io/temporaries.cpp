#include "io/temporaries.h"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <system_error>
#include <tuple>
#include <utility>

#include "asperity/core/errors.h"

namespace asperity::detail {
namespace {

// The signal handler's list: a slot is free (0), being filled (1) or holds a path (2). Fixed
// storage, so that the handler neither allocates nor locks; a temporary that finds no free
// slot is only unprotected against signals (its owner and the next run still remove it).
constexpr int kSlots = 128;
std::array<std::atomic<int>, kSlots> g_state{};
char g_paths[kSlots][PATH_MAX];
std::atomic<int> g_deferring{0}, g_pending{0};
std::once_flag g_install;

void remove_listed_and_die(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_state[i].load(std::memory_order_acquire) == 2) ::unlink(g_paths[i]);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  // Inside the handler the signal is blocked: it is delivered, with the default action, when
  // the handler returns; outside (a deferred signal) at once.
  ::raise(sig);
}

extern "C" void on_termination_signal(int sig) {
  if (g_deferring.load() > 0) {
    g_pending.store(sig);
    return;
  }
  const int saved = errno;
  remove_listed_and_die(sig);
  errno = saved;
}

void install_handlers() {
  for (const int sig : {SIGTERM, SIGINT}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;  // not ours
    struct sigaction sa {};
    sa.sa_handler = on_termination_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
  }
}

void protect(const std::string& path) {
  std::call_once(g_install, install_handlers);
  if (path.size() >= PATH_MAX) return;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_state[i].compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
    g_state[i].store(2, std::memory_order_release);
    return;
  }
}

// Folders already cleaned by this process (a batch writes thousands of outputs into one
// folder: one scan, not one per output), by path and identity: a folder removed and another
// made at the same path, or with a reused inode, is scanned again.
std::mutex g_folders_mutex;
std::set<std::tuple<std::string, dev_t, ino_t>> g_folders;

void clean_once(const std::string& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return;
  std::error_code ec;
  std::string key = std::filesystem::absolute(dir, ec).lexically_normal().string();
  {
    const std::lock_guard<std::mutex> lock(g_folders_mutex);
    if (!g_folders.insert({std::move(key), st.st_dev, st.st_ino}).second) return;
  }
  remove_stale_temporaries(dir);
}

// The owner's PID of a name of asperity's temporaries, or 0: a hidden name holding
// ".asperity-DIGITS" followed by '-', '.' or its end.
pid_t owner_of(std::string_view name) {
  if (name.size() < 2 || name[0] != '.') return 0;
  constexpr std::string_view kTag = ".asperity-";
  for (size_t at = name.find(kTag); at != std::string_view::npos; at = name.find(kTag, at + 1)) {
    size_t i = at + kTag.size();
    long long pid = 0;
    const size_t first = i;
    while (i < name.size() && i - first < 10 && name[i] >= '0' && name[i] <= '9')
      pid = pid * 10 + (name[i++] - '0');
    if (i == first || pid <= 0 || pid > INT_MAX) continue;
    if (i == name.size() || name[i] == '-' || name[i] == '.') return static_cast<pid_t>(pid);
  }
  return 0;
}

std::mutex g_outputs_mutex;
struct OutputEntry {
  std::string target;
  bool written = false;
};
std::map<std::string, OutputEntry> g_outputs;

}  // namespace

int remove_stale_temporaries(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  int removed = 0;
  const pid_t self = ::getpid();
  while (const dirent* e = ::readdir(d)) {
    const pid_t pid = owner_of(e->d_name);
    if (pid == 0 || pid == self) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to signal)
    struct stat st {};
    if (::fstatat(::dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode))
      continue;
    if (::unlinkat(::dirfd(d), e->d_name, 0) == 0) ++removed;
  }
  ::closedir(d);
  return removed;
}

Temporary create_temporary(const std::string& target, std::string_view suffix) {
  const std::filesystem::path p(target);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  clean_once(dir.string());
  // Keep the name well under NAME_MAX whatever the target's name length.
  std::string name = ".";
  name += p.filename().string().substr(0, 160);
  name += ".asperity-" + std::to_string(::getpid()) + "-XXXXXX";
  name += suffix;
  std::string path = (dir / name).string();
  const int fd = ::mkostemps(path.data(), static_cast<int>(suffix.size()), O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw IoError("cannot write '" + target +
                  "': " + std::error_code(err, std::generic_category()).message());
  }
  protect(path);
  return {fd, std::move(path)};
}

void forget_temporary(const std::string& path) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_state[i].load(std::memory_order_acquire) != 2 || path != g_paths[i]) continue;
    g_state[i].store(0, std::memory_order_release);
    return;
  }
}

DeferSignals::DeferSignals() {
  ++g_deferring;
}

DeferSignals::~DeferSignals() {
  if (--g_deferring != 0) return;
  if (const int sig = g_pending.exchange(0); sig != 0) remove_listed_and_die(sig);
}

void register_output(const std::string& temp, const std::string& target) {
  const std::lock_guard<std::mutex> lock(g_outputs_mutex);
  g_outputs[temp] = {target, false};
}

void unregister_output(const std::string& temp) {
  const std::lock_guard<std::mutex> lock(g_outputs_mutex);
  g_outputs.erase(temp);
}

std::string output_target(const std::string& temp) {
  const std::lock_guard<std::mutex> lock(g_outputs_mutex);
  const auto it = g_outputs.find(temp);
  return it == g_outputs.end() ? std::string() : it->second.target;
}

void mark_output_written(const std::string& temp) {
  const std::lock_guard<std::mutex> lock(g_outputs_mutex);
  const auto it = g_outputs.find(temp);
  if (it != g_outputs.end()) it->second.written = true;
}

bool output_written(const std::string& temp) {
  const std::lock_guard<std::mutex> lock(g_outputs_mutex);
  const auto it = g_outputs.find(temp);
  return it != g_outputs.end() && it->second.written;
}

}  // namespace asperity::detail
