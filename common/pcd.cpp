#include "common/pcd.hpp"

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "common/error.hpp"

namespace mineloop {
namespace {

void checkShape(const CloudColumns& cloud) {
  if (cloud.names.size() != cloud.columns.size()) {
    throw std::invalid_argument("cloud: names and columns differ in number");
  }
  for (const auto& c : cloud.columns) {
    if (c.size() != cloud.size()) throw std::invalid_argument("cloud: columns differ in length");
  }
}

}  // namespace

std::string encodePcd(const CloudColumns& cloud) {
  checkShape(cloud);
  std::ostringstream h;
  const std::size_t n = cloud.size(), f = cloud.names.size();
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& name : cloud.names) h << ' ' << name;
  h << "\nSIZE";
  for (std::size_t k = 0; k < f; ++k) h << " 4";
  h << "\nTYPE";
  for (std::size_t k = 0; k < f; ++k) h << " F";
  h << "\nCOUNT";
  for (std::size_t k = 0; k < f; ++k) h << " 1";
  h << "\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  std::string out = h.str();
  const std::size_t header = out.size();
  out.resize(header + n * f * 4);
  char* p = out.data() + header;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < f; ++k, p += 4) std::memcpy(p, &cloud.columns[k][i], 4);
  }
  return out;
}

CloudColumns decodePcd(std::string_view bytes) {
  CloudColumns cloud;
  std::size_t pos = 0, points = 0;
  bool have_data = false;
  while (pos < bytes.size() && !have_data) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) throw InputError("PCD: header has no DATA line");
    std::istringstream line{std::string(bytes.substr(pos, end - pos))};
    pos = end + 1;
    std::string key;
    line >> key;
    if (key.empty() || key[0] == '#') continue;
    if (key == "FIELDS") {
      for (std::string name; line >> name;) cloud.names.push_back(name);
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      for (std::string v; line >> v;) {
        const bool ok = (key == "SIZE" && v == "4") || (key == "TYPE" && v == "F") ||
                        (key == "COUNT" && v == "1");
        if (!ok) throw InputError("PCD: only single 4-byte float fields are supported");
      }
    } else if (key == "POINTS") {
      line >> points;
    } else if (key == "DATA") {
      std::string kind;
      line >> kind;
      if (kind != "binary") throw InputError("PCD: DATA " + kind + " is not supported");
      have_data = true;
    }
  }
  if (!have_data || cloud.names.empty()) throw InputError("PCD: incomplete header");
  const std::size_t f = cloud.names.size();
  if (bytes.size() - pos != points * f * 4) {
    throw InputError("PCD: body has " + std::to_string(bytes.size() - pos) + " bytes, expected " +
                     std::to_string(points * f * 4));
  }
  cloud.columns.assign(f, std::vector<float>(points));
  const char* p = bytes.data() + pos;
  for (std::size_t i = 0; i < points; ++i) {
    for (std::size_t k = 0; k < f; ++k, p += 4) std::memcpy(&cloud.columns[k][i], p, 4);
  }
  return cloud;
}

std::string encodePointPly(const CloudColumns& cloud) {
  checkShape(cloud);
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\nelement vertex " << cloud.size() << "\n";
  for (const auto& name : cloud.names) out << "property float " << name << "\n";
  out << "end_header\n";
  out.precision(7);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (std::size_t k = 0; k < cloud.names.size(); ++k) {
      out << (k ? " " : "") << cloud.columns[k][i];
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace mineloop
