#include "apps/staging.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <set>
#include <string>
#include <system_error>
#include <thread>

namespace mineloop::app {
namespace {

const std::string kPrefix = ".mineloop-staging-";

std::mutex& registryMutex() {
  static std::mutex m;
  return m;
}

std::set<std::filesystem::path>& registry() {
  static std::set<std::filesystem::path> dirs;
  return dirs;
}

std::string hostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "host";
  std::string out(name);
  for (char& c : out)
    if (c == '/' || c == '-') c = '_';
  return out.empty() ? "host" : out;
}

/// The PID of a staging directory of this host (`name` is .mineloop-staging-HOST-PID), or -1.
long pidOf(const std::string& name, const std::string& host) {
  const std::string head = kPrefix + host + "-";
  if (name.rfind(head, 0) != 0) return -1;
  const std::string digits = name.substr(head.size());
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(digits);
}

int signal_pipe[2] = {-1, -1};

/// Async-signal-safe: only hands the signal to the watcher thread.
void onSignal(int sig) {
  const int saved = errno;
  [[maybe_unused]] const ssize_t n = ::write(signal_pipe[1], &sig, sizeof(sig));
  errno = saved;
}

}  // namespace

std::filesystem::path stagingDir(const std::filesystem::path& out_dir) {
  removeStaleStaging(out_dir);
  return out_dir / (kPrefix + hostName() + "-" + std::to_string(::getpid()));
}

int removeStaleStaging(const std::filesystem::path& out_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(out_dir, ec)) return 0;
  const std::string host = hostName();
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out_dir, ec)) {
    const long pid = pidOf(entry.path().filename().string(), host);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours
    std::error_code rm;
    std::filesystem::remove_all(entry.path(), rm);
    removed += !rm;
  }
  return removed;
}

void removeStagingOnSignals() {
  if (signal_pipe[0] >= 0 || ::pipe2(signal_pipe, O_CLOEXEC) != 0) return;
  std::thread([] {
    int sig = 0;
    while (::read(signal_pipe[0], &sig, sizeof(sig)) != static_cast<ssize_t>(sizeof(sig))) {
      if (errno != EINTR) return;
    }
    {
      const std::lock_guard<std::mutex> lock(registryMutex());
      for (const std::filesystem::path& dir : registry()) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
      }
    }
    std::cerr << "mineloop: stopped by signal " << sig << "; its staging directories are removed\n";
    std::_Exit(128 + sig);
  }).detach();
  struct sigaction action = {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction now = {};
    // A signal the process was started ignoring (nohup, a background job's SIGINT) stays so.
    if (::sigaction(sig, nullptr, &now) == 0 && now.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &action, nullptr);
  }
}

void trackStaging(const std::filesystem::path& dir) {
  const std::lock_guard<std::mutex> lock(registryMutex());
  registry().insert(dir);
}

void untrackStaging(const std::filesystem::path& dir) {
  const std::lock_guard<std::mutex> lock(registryMutex());
  registry().erase(dir);
}

}  // namespace mineloop::app
