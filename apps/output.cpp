#include "apps/output.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "apps/staging.hpp"
#include "common/error.hpp"

namespace mineloop::app {
namespace {

void writeBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw std::runtime_error("cannot write " + path.string());
  }
}

void createDirectories(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("cannot create directory " + dir.string() + ": " + ec.message());
}

}  // namespace

struct OutputSet::Spool {
  std::filesystem::path dir;
  std::filesystem::path created;  ///< the outermost directory making `dir` created
  std::size_t spill_bytes = 0;
  std::size_t next = 0;  ///< spool files are numbered, whatever their names
  ~Spool() {
    // The spool, then the directories made for it that are still empty (no commit).
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    untrackStaging(dir);
    if (created.empty() || created == dir) return;
    for (std::filesystem::path p = dir.parent_path(); std::filesystem::remove(p, ec);
         p = p.parent_path())
      if (p == created) break;
  }
  /// A new spool file, written by `write`; removed if writing fails.
  std::filesystem::path put(const std::function<void(std::ostream&)>& write) {
    const std::filesystem::path path = dir / (std::to_string(next++) + ".part");
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    write(out);
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(path, ec);
      throw std::runtime_error("cannot write " + path.string());
    }
    return path;
  }
};

OutputSet::OutputSet(const std::filesystem::path& spool, std::size_t spill_bytes)
    : spool_(std::make_shared<Spool>()) {
  const std::filesystem::path dir = std::filesystem::absolute(spool);
  for (std::filesystem::path p = dir; !p.empty() && !std::filesystem::exists(p);
       p = p.parent_path())
    spool_->created = p;
  spool_->dir = dir;
  trackStaging(dir);  // before it exists: a signal now still removes it
  createDirectories(dir);
  spool_->spill_bytes = spill_bytes;
}

void OutputSet::add(std::string name, std::string bytes) {
  if (spool_ && bytes.size() >= spool_->spill_bytes) {
    files_.push_back({std::move(name), {}, spool_->put([&](std::ostream& o) {
                        o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
                      })});
    return;
  }
  files_.push_back({std::move(name), std::move(bytes), {}});
}

void OutputSet::addWritten(std::string name, const std::function<void(std::ostream&)>& write) {
  if (!spool_) {
    std::ostringstream out;
    write(out);
    add(std::move(name), out.str());
    return;
  }
  files_.push_back({std::move(name), {}, spool_->put(write)});
}

void OutputSet::addAll(const OutputSet& other, const std::string& prefix) {
  for (const Entry& e : other.files_)
    add(prefix + e.name, e.spooled.empty() ? e.bytes : readFile(e.spooled));
}

void OutputSet::commit(const std::filesystem::path& dir) const {
  createDirectories(dir);
  for (const Entry& e : files_) {
    const std::filesystem::path target = dir / e.name;
    const std::filesystem::path tmp =
        target.parent_path() / ("." + target.filename().string() + ".tmp");
    createDirectories(target.parent_path());
    std::error_code ec;
    if (e.spooled.empty()) {
      writeBytes(tmp, e.bytes);
    } else {
      std::filesystem::rename(e.spooled, tmp, ec);  // the same file system: no copy
      if (ec) {
        ec.clear();
        std::filesystem::copy_file(e.spooled, tmp,
                                   std::filesystem::copy_options::overwrite_existing, ec);
        if (ec) throw std::runtime_error("cannot write " + tmp.string() + ": " + ec.message());
      }
    }
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot rename into " + target.string());
    }
  }
}

std::vector<std::string> OutputSet::names() const {
  std::vector<std::string> out;
  for (const Entry& e : files_) out.push_back(e.name);
  return out;
}

const OutputSet::Entry& OutputSet::find(const std::string& name) const {
  for (const Entry& e : files_)
    if (e.name == name) return e;
  throw std::out_of_range("no staged file " + name);
}

bool OutputSet::contains(const std::string& name) const {
  for (const Entry& e : files_)
    if (e.name == name) return true;
  return false;
}

std::string OutputSet::read(const std::string& name) const {
  const Entry& e = find(name);
  return e.spooled.empty() ? e.bytes : readFile(e.spooled);
}

std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mineloop::app
