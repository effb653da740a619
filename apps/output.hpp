#pragma once
/// Writing a stage's files so that nothing half-written is ever left behind: every file is
/// staged, then written to DIR/.name.tmp and renamed into place. A set made with a spool
/// directory stages large files there as they are added instead of in memory (a mine's
/// thousands of scans), and moves them into place on commit; the spool directory goes with the
/// set, whatever happens.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace mineloop::app {

class OutputSet {
 public:
  /// Files staged in memory.
  OutputSet() = default;
  /// Files of at least `spill_bytes` staged under `spool` (created now; removed, with anything
  /// left in it, when the last copy of the set goes). `spool` should be on the file system of
  /// the directory the set is committed to, so that commit renames rather than copies.
  explicit OutputSet(const std::filesystem::path& spool, std::size_t spill_bytes = 64 * 1024);

  /// Stage one file (path relative to the output directory).
  void add(std::string name, std::string bytes);
  /// Stage one file written by `write`: into the spool directory as it writes, when the set
  /// has one (a file too large to hold in memory), else into memory.
  void addWritten(std::string name, const std::function<void(std::ostream&)>& write);
  /// Stage every file of `other`, its names prefixed by `prefix`.
  void addAll(const OutputSet& other, const std::string& prefix = "");
  /// Creates the directory and commits every staged file atomically, one by one (spooled files
  /// are moved: a set commits once).
  void commit(const std::filesystem::path& dir) const;

  /// The staged names, in the order they were added.
  std::vector<std::string> names() const;
  bool contains(const std::string& name) const;
  /// The bytes of a staged file; throws std::out_of_range when there is none of that name.
  std::string read(const std::string& name) const;

 private:
  struct Spool;
  struct Entry {
    std::string name;
    std::string bytes;        ///< in memory, when `spooled` is empty
    std::filesystem::path spooled;  ///< its file under the spool directory
  };
  const Entry& find(const std::string& name) const;
  std::vector<Entry> files_;
  std::shared_ptr<Spool> spool_;
};

/// Reads a whole file; throws InputError naming the path when it cannot.
std::string readFile(const std::filesystem::path& path);

}  // namespace mineloop::app
