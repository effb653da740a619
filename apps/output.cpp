#include "apps/output.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "common/error.hpp"

namespace mineloop::app {

void OutputSet::addAll(const OutputSet& other, const std::string& prefix) {
  for (const auto& [name, bytes] : other.files_) files_.emplace_back(prefix + name, bytes);
}

void OutputSet::add(std::string name, std::string bytes) {
  files_.emplace_back(std::move(name), std::move(bytes));
}

void OutputSet::commit(const std::filesystem::path& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("cannot create output directory " + dir.string() + ": " + ec.message());
  for (const auto& [name, bytes] : files_) {
    const std::filesystem::path target = dir / name;
    const std::filesystem::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp");
    std::filesystem::create_directories(target.parent_path(), ec);
    if (ec) throw InputError("cannot create directory " + target.parent_path().string() + ": " + ec.message());
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      out.close();
      if (!out) {
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("cannot write " + tmp.string());
      }
    }
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot rename into " + target.string());
    }
  }
}

std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mineloop::app
