#pragma once
/// Writing a stage's files so that nothing half-written is ever left behind: every file is
/// staged in memory, then written to DIR/.name.tmp and renamed into place.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace mineloop::app {

class OutputSet {
 public:
  /// Stage one file (path relative to the output directory).
  void add(std::string name, std::string bytes);
  /// Stage every file of `other`, its names prefixed by `prefix`.
  void addAll(const OutputSet& other, const std::string& prefix = "");
  /// Creates the directory and commits every staged file atomically, one by one.
  void commit(const std::filesystem::path& dir) const;
  const std::vector<std::pair<std::string, std::string>>& files() const { return files_; }

 private:
  std::vector<std::pair<std::string, std::string>> files_;
};

/// Reads a whole file; throws InputError naming the path when it cannot.
std::string readFile(const std::filesystem::path& path);

}  // namespace mineloop::app
