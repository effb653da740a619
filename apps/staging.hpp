#pragma once
/// A command's staging directories (OutputSet spools) never outlive it: they are removed when
/// their set goes, when the process is stopped by SIGINT, SIGTERM or SIGHUP, and, for a process
/// killed outright (SIGKILL, the kernel's out-of-memory killer), by the next command that stages
/// into the same output directory on the same host.
#include <filesystem>

namespace mineloop::app {

/// The staging directory of this process in `out_dir`: .mineloop-staging-HOST-PID. Removes the
/// ones of this host whose process is gone.
std::filesystem::path stagingDir(const std::filesystem::path& out_dir);

/// Removes the staging directories of `out_dir` left by dead processes of this host; returns
/// how many.
int removeStaleStaging(const std::filesystem::path& out_dir);

/// Called once at the start of main: SIGINT, SIGTERM and SIGHUP are handed (through a pipe,
/// the only thing the handler does) to a thread that removes the live staging directories,
/// says so on stderr and exits with 128 + the signal. A signal the process was started
/// ignoring (nohup, SIGINT of a background job) stays ignored.
void removeStagingOnSignals();

/// The registry of live staging directories (OutputSet's spool adds and removes its own).
void trackStaging(const std::filesystem::path& dir);
void untrackStaging(const std::filesystem::path& dir);

}  // namespace mineloop::app
