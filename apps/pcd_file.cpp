#include "apps/pcd_file.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>

#include "apps/output.hpp"
#include "common/error.hpp"

namespace mineloop::app {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw InputError(path.string() + ": " + what);
}

/// PCL's console capped at errors while it lives (PCL's warnings name no file; its errors are
/// always followed by an InputError that does).
class ConsoleCap {
 public:
  ConsoleCap() : saved_(pcl::console::getVerbosityLevel()) {
    if (saved_ > pcl::console::L_ERROR) pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  }
  ~ConsoleCap() { pcl::console::setVerbosityLevel(saved_); }
  ConsoleCap(const ConsoleCap&) = delete;
  ConsoleCap& operator=(const ConsoleCap&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL saved_;
};

/// Whitespace-separated tokens of one line, as PCL splits them (" \t\r").
std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while ((p = line.find_first_not_of(" \t\r", p)) != std::string::npos) {
    const std::size_t e = line.find_first_of(" \t\r", p);
    out.push_back(line.substr(p, e == std::string::npos ? e : e - p));
    p = e;
  }
  return out;
}

/// Bytes the header makes PCL allocate (POINTS times the point size from SIZE and COUNT), read
/// before PCL reads it: a corrupt POINTS or COUNT must not become a huge allocation. Infinite
/// for a negative value.
double announcedBytes(const std::string& bytes) {
  std::istringstream in(bytes);
  std::string line;
  std::vector<double> sizes, counts;
  double points = 0.0;
  std::size_t fields = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    std::vector<double> v;
    for (std::size_t k = 1; k < t.size(); ++k) v.push_back(std::strtod(t[k].c_str(), nullptr));
    for (const double x : v)
      if (x < 0.0) return std::numeric_limits<double>::infinity();
    if (t[0] == "FIELDS" || t[0] == "COLUMNS") fields = v.size();
    if (t[0] == "SIZE") sizes = v;
    if (t[0] == "COUNT") counts = v;
    if (t[0] == "POINTS" && !v.empty()) points = v[0];
    if (t[0] == "DATA") break;
  }
  double step = 0.0;  // PCL's defaults: 4 bytes, count 1
  for (std::size_t k = 0; k < fields; ++k)
    step += (k < sizes.size() ? sizes[k] : 4.0) * (k < counts.size() ? counts[k] : 1.0);
  return points * step;
}

/// No encoding holds more than 100 bytes of points per byte of file (an LZF block decompresses
/// to at most about 90 times its size).
void checkAnnounced(const std::string& bytes, const std::filesystem::path& path) {
  const double announced = announcedBytes(bytes);
  if (announced <= 100.0 * static_cast<double>(bytes.size()) + 4096.0) return;
  if (std::isinf(announced)) fail(path, "corrupt PCD header: a negative POINTS, SIZE or COUNT");
  char what[200];
  std::snprintf(what, sizeof what,
                "the PCD header announces %.0f bytes of points, more than a file of %zu bytes "
                "holds (truncated, or a corrupt POINTS, SIZE or COUNT)",
                announced, bytes.size());
  fail(path, what);
}

/// The word after DATA on the header's last line (which ends at data_idx).
std::string dataKind(const std::string& bytes, unsigned data_idx,
                     const std::filesystem::path& path) {
  if (data_idx == 0 || data_idx > bytes.size() || bytes[data_idx - 1] != '\n')
    fail(path, "no PCD header ending with a DATA line (not a PCD file, or truncated)");
  const std::size_t previous = data_idx < 2 ? std::string::npos : bytes.rfind('\n', data_idx - 2);
  const std::size_t from = previous == std::string::npos ? 0 : previous + 1;
  const std::vector<std::string> t = tokens(bytes.substr(from, data_idx - 1 - from));
  if (t.size() < 2 || t[0] != "DATA")
    fail(path, "no PCD header ending with a DATA line (not a PCD file, or truncated)");
  if (t[1] != "ascii" && t[1] != "binary" && t[1] != "binary_compressed")
    fail(path, "DATA " + t[1] + " (PCD has ascii, binary and binary_compressed)");
  return t[1];
}

/// Every point line of an ascii body has one number per field element. PCL's own reader only
/// warns (without the file name) and leaves such a point zero.
void checkAscii(const std::string& bytes, unsigned data_idx, const pcl::PCLPointCloud2& cloud,
                const std::filesystem::path& path) {
  std::size_t elements = 0;
  for (const pcl::PCLPointField& f : cloud.fields) elements += f.count;
  const std::size_t points = std::size_t{cloud.width} * cloud.height;
  std::istringstream body(bytes.substr(data_idx));
  std::string line;
  std::size_t point = 0, line_no = 0;
  while (point < points && std::getline(body, line)) {
    ++line_no;
    if (line.empty()) continue;  // as PCL does
    const std::vector<std::string> t = tokens(line);
    const std::string where =
        "point " + std::to_string(point + 1) + " (body line " + std::to_string(line_no) + ")";
    if (t.size() != elements)
      fail(path, where + " has " + std::to_string(t.size()) + " values, the fields have " +
                     std::to_string(elements));
    for (const std::string& v : t) {
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0') fail(path, where + ": \"" + v + "\" is not a number");
    }
    ++point;
  }
  if (point < points)
    fail(path, "truncated: the ascii body has " + std::to_string(point) + " points, POINTS says " +
                   std::to_string(points));
}

/// The body holds what the header announces, so that PCL never reads past the file.
void checkBinary(const std::string& bytes, unsigned data_idx, const pcl::PCLPointCloud2& cloud,
                 bool compressed, const std::filesystem::path& path) {
  const std::size_t body = bytes.size() - data_idx, need = cloud.data.size();
  const std::string points = std::to_string(std::size_t{cloud.width} * cloud.height);
  if (!compressed) {
    if (body < need)
      fail(path, "truncated: the binary body has " + std::to_string(body) +
                     " bytes, the header asks for " + std::to_string(need) + " (" + points +
                     " points of " + std::to_string(cloud.point_step) + " bytes)");
    return;
  }
  if (body < 8) fail(path, "truncated: the binary_compressed body has no block sizes");
  std::uint32_t packed = 0, unpacked = 0;  // little endian, as PCL writes them
  std::memcpy(&packed, bytes.data() + data_idx, 4);
  std::memcpy(&unpacked, bytes.data() + data_idx + 4, 4);
  if (unpacked != need)
    fail(path, "corrupt: the compressed block unpacks to " + std::to_string(unpacked) +
                   " bytes, the header asks for " + std::to_string(need) + " (" + points +
                   " points of " + std::to_string(cloud.point_step) + " bytes)");
  if (body - 8 < packed)
    fail(path, "truncated: the compressed block has " + std::to_string(body - 8) +
                   " bytes, its size says " + std::to_string(packed));
}

/// Column of `n` values of type T, `step` bytes apart from `p`, as float.
template <typename T>
std::vector<float> convert(const std::uint8_t* p, std::size_t n, std::size_t step) {
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i, p += step) {
    T v;
    std::memcpy(&v, p, sizeof v);
    out[i] = static_cast<float>(v);
  }
  return out;
}

std::vector<float> convert(std::uint8_t type, const std::uint8_t* p, std::size_t n,
                           std::size_t step) {
  using F = pcl::PCLPointField;
  switch (type) {
    case F::BOOL: {  // a byte; any non-zero value is true
      std::vector<float> out = convert<std::uint8_t>(p, n, step);
      for (float& v : out) v = v != 0.0f ? 1.0f : 0.0f;
      return out;
    }
    case F::INT8:
      return convert<std::int8_t>(p, n, step);
    case F::UINT8:
      return convert<std::uint8_t>(p, n, step);
    case F::INT16:
      return convert<std::int16_t>(p, n, step);
    case F::UINT16:
      return convert<std::uint16_t>(p, n, step);
    case F::INT32:
      return convert<std::int32_t>(p, n, step);
    case F::UINT32:
      return convert<std::uint32_t>(p, n, step);
    case F::INT64:
      return convert<std::int64_t>(p, n, step);
    case F::UINT64:
      return convert<std::uint64_t>(p, n, step);
    case F::FLOAT32:
      return convert<float>(p, n, step);
    default:
      return convert<double>(p, n, step);  // FLOAT64; checkFields rejects the rest
  }
}

/// Every field of a known type and inside the point.
void checkFields(const pcl::PCLPointCloud2& cloud, const std::filesystem::path& path) {
  if (cloud.fields.empty()) fail(path, "the PCD header has no FIELDS");
  for (const pcl::PCLPointField& f : cloud.fields) {
    const int size = pcl::getFieldSize(f.datatype);
    if (size == 0) fail(path, "field \"" + f.name + "\" has a SIZE and TYPE PCL does not know");
    if (f.offset + std::size_t{f.count} * size > cloud.point_step)
      fail(path, "field \"" + f.name + "\" lies outside the point (SIZE or COUNT wrong)");
  }
  if (cloud.data.size() != std::size_t{cloud.width} * cloud.height * cloud.point_step)
    fail(path, "the PCD header's WIDTH, HEIGHT and POINTS disagree");
}

CloudColumns toColumns(const pcl::PCLPointCloud2& cloud, const std::filesystem::path& path) {
  CloudColumns out;
  std::set<std::string> seen;
  const std::size_t n = std::size_t{cloud.width} * cloud.height;
  for (const pcl::PCLPointField& f : cloud.fields) {
    if (f.name == "_") continue;  // padding
    const std::size_t size = static_cast<std::size_t>(pcl::getFieldSize(f.datatype));
    for (std::size_t c = 0; c < f.count; ++c) {
      const std::string name = f.count == 1 ? f.name : f.name + "_" + std::to_string(c);
      if (!seen.insert(name).second) fail(path, "field \"" + name + "\" appears twice");
      out.names.push_back(name);
      out.columns.push_back(
          convert(f.datatype, cloud.data.data() + f.offset + c * size, n, cloud.point_step));
    }
  }
  return out;
}

}  // namespace

CloudColumns readPcdFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a PCD file");
  std::string bytes;
  try {
    bytes = readFile(path);
  } catch (const InputError&) {
    fail(path, "cannot be read");
  }
  checkAnnounced(bytes, path);
  const ConsoleCap cap;
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned data_idx = 0;
  std::istringstream in(bytes, std::ios::in | std::ios::binary);
  int rc = -1;
  std::string step = "header";
  try {
    rc = reader.readHeader(in, cloud, origin, orientation, version, data_type, data_idx);
    if (rc < 0) fail(path, "PCL rejected the PCD header (PCL's message is printed above)");
    step = dataKind(bytes, data_idx, path) + " body";
    checkFields(cloud, path);
    if (cloud.data.empty()) return toColumns(cloud, path);
    if (step == "ascii body") {
      checkAscii(bytes, data_idx, cloud, path);
      in.clear();
      in.seekg(data_idx);
      rc = reader.readBodyASCII(in, cloud, version);
    } else {
      const bool compressed = step == "binary_compressed body";
      checkBinary(bytes, data_idx, cloud, compressed, path);
      rc = reader.readBodyBinary(reinterpret_cast<const unsigned char*>(bytes.data()), cloud,
                                 version, compressed, data_idx);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, "PCL could not read the PCD " + step + " (" + e.what() + ")");
  }
  if (rc < 0)
    fail(path, "PCL could not read the PCD " + step + " (PCL's message is printed above)");
  return toColumns(cloud, path);
}

}  // namespace mineloop::app
