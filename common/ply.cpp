#include "common/ply.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "common/error.hpp"

namespace mineloop {
namespace {

constexpr std::size_t kFaceRecordBytes = 1 + 3 * 4 + 1;  // count, 3 indices, label
constexpr std::uint8_t kMaxLabel = static_cast<std::uint8_t>(SurfaceLabel::kClutter);

void putU32(std::string& out, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) {
    out.push_back(static_cast<char>((v >> shift) & 0xFFu));
  }
}

std::uint64_t getLE(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string quoted(std::string_view line) {
  return "'" + std::string(line) + "'";
}

/// Size in bytes of a PLY scalar type for a vertex coordinate (float or double), else 0.
int coordinateBytes(std::string_view type) {
  if (type == "float" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

bool isUchar(std::string_view type) {
  return type == "uchar" || type == "uint8";
}
bool isInt(std::string_view type) {
  return type == "int" || type == "int32";
}

std::uint64_t parseCount(std::string_view text, std::string_view line) {
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() ||
      value > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
    throw InputError("PLY: bad element count in header line " + quoted(line));
  }
  return value;
}

}  // namespace

std::string encodePly(const TriMesh& mesh) {
  if (mesh.labels.size() != mesh.triangles.size()) {
    throw InputError("encodePly: " + std::to_string(mesh.labels.size()) + " labels for " +
                     std::to_string(mesh.triangles.size()) + " triangles");
  }
  std::string out;
  out += "ply\nformat binary_little_endian 1.0\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nproperty uchar label\nend_header\n";
  out.reserve(out.size() + mesh.vertices.size() * 12 + mesh.triangles.size() * kFaceRecordBytes);
  for (const Eigen::Vector3d& v : mesh.vertices) {
    for (int k = 0; k < 3; ++k) putU32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v[k])));
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    out.push_back(static_cast<char>(3));
    for (int k = 0; k < 3; ++k) {
      putU32(out, std::bit_cast<std::uint32_t>(static_cast<std::int32_t>(mesh.triangles[t][k])));
    }
    out.push_back(static_cast<char>(static_cast<std::uint8_t>(mesh.labels[t])));
  }
  return out;
}

TriMesh decodePly(std::string_view bytes) {
  // ---- header -------------------------------------------------------------------------
  std::size_t pos = 0;
  auto nextLine = [&](std::string_view& line) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) return false;
    line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    return true;
  };
  std::string_view line;
  if (!nextLine(line) || line != "ply") throw InputError("PLY: not a PLY file (no 'ply' magic)");

  enum class Section { kNone, kVertex, kFace };
  Section section = Section::kNone;
  bool have_format = false, have_vertex = false, have_face = false, ended = false;
  std::uint64_t n_vertices = 0, n_faces = 0;
  std::vector<std::string_view> vertex_props;
  std::vector<int> vertex_bytes;
  int face_props = 0;
  while (nextLine(line)) {
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "end_header") {
      ended = true;
      break;
    }
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3 || t[1] != "binary_little_endian" || t[2] != "1.0") {
        throw InputError("PLY: unsupported format " + quoted(line) +
                         " (only binary_little_endian 1.0)");
      }
      have_format = true;
    } else if (t[0] == "element") {
      if (t.size() != 3) throw InputError("PLY: bad element line " + quoted(line));
      if (t[1] == "vertex" && !have_vertex && !have_face) {
        n_vertices = parseCount(t[2], line);
        have_vertex = true;
        section = Section::kVertex;
      } else if (t[1] == "face" && have_vertex && !have_face) {
        n_faces = parseCount(t[2], line);
        have_face = true;
        section = Section::kFace;
      } else {
        throw InputError("PLY: unexpected element " + quoted(line) +
                         " (expected 'vertex' then 'face')");
      }
    } else if (t[0] == "property") {
      if (section == Section::kVertex) {
        const int size = t.size() == 3 ? coordinateBytes(t[1]) : 0;
        if (size == 0) {
          throw InputError("PLY: unsupported vertex property " + quoted(line) +
                           " (expected float or double x, y, z)");
        }
        vertex_props.push_back(t[2]);
        vertex_bytes.push_back(size);
      } else if (section == Section::kFace) {
        const bool ok = face_props == 0
                            ? t.size() == 5 && t[1] == "list" && isUchar(t[2]) && isInt(t[3]) &&
                                  t[4] == "vertex_indices"
                            : face_props == 1 && t.size() == 3 && isUchar(t[1]) && t[2] == "label";
        if (!ok) {
          throw InputError("PLY: unexpected face property " + quoted(line) +
                           " (expected 'list uchar int vertex_indices' then 'uchar label')");
        }
        ++face_props;
      } else {
        throw InputError("PLY: property before any element: " + quoted(line));
      }
    } else {
      throw InputError("PLY: unknown header line " + quoted(line));
    }
  }
  if (!ended) throw InputError("PLY: header has no end_header line");
  if (!have_format) throw InputError("PLY: header has no format line");
  if (!have_vertex || !have_face) throw InputError("PLY: header needs a vertex and a face element");
  if (vertex_props.size() != 3 || vertex_props[0] != "x" || vertex_props[1] != "y" ||
      vertex_props[2] != "z") {
    throw InputError("PLY: vertex properties must be exactly x, y, z");
  }
  if (face_props != 2) throw InputError("PLY: face needs vertex_indices and label properties");

  // ---- body ---------------------------------------------------------------------------
  const std::size_t vertex_size =
      static_cast<std::size_t>(vertex_bytes[0] + vertex_bytes[1] + vertex_bytes[2]);
  const std::size_t expected = n_vertices * vertex_size + n_faces * kFaceRecordBytes;
  const std::size_t available = bytes.size() - pos;
  if (available < expected) {
    throw InputError("PLY: truncated: the header announces " + std::to_string(n_vertices) +
                     " vertices and " + std::to_string(n_faces) + " faces (" +
                     std::to_string(expected) + " bytes) but only " + std::to_string(available) +
                     " bytes follow");
  }
  if (available > expected) {
    throw InputError("PLY: " + std::to_string(available - expected) +
                     " unexpected bytes after the last face");
  }
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + pos;

  TriMesh mesh;
  mesh.vertices.resize(n_vertices);
  for (std::size_t v = 0; v < n_vertices; ++v) {
    for (int k = 0; k < 3; ++k) {
      const int size = vertex_bytes[static_cast<std::size_t>(k)];
      const std::uint64_t raw = getLE(p, size);
      const double value =
          size == 4 ? static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)))
                    : std::bit_cast<double>(raw);
      if (!std::isfinite(value)) {
        throw InputError("PLY: vertex " + std::to_string(v) + " has a non-finite coordinate");
      }
      mesh.vertices[v][k] = value;
      p += size;
    }
  }
  mesh.triangles.resize(n_faces);
  mesh.labels.resize(n_faces);
  for (std::size_t f = 0; f < n_faces; ++f) {
    if (p[0] != 3) {
      throw InputError("PLY: face " + std::to_string(f) + " has " + std::to_string(p[0]) +
                       " vertices; only triangles are supported");
    }
    for (int k = 0; k < 3; ++k) {
      const auto index =
          std::bit_cast<std::int32_t>(static_cast<std::uint32_t>(getLE(p + 1 + 4 * k, 4)));
      if (index < 0 || static_cast<std::uint64_t>(index) >= n_vertices) {
        throw InputError("PLY: face " + std::to_string(f) + " references vertex " +
                         std::to_string(index) + " but there are " + std::to_string(n_vertices) +
                         " vertices");
      }
      mesh.triangles[f][k] = index;
    }
    const std::uint8_t label = p[13];
    if (label > kMaxLabel) {
      throw InputError("PLY: face " + std::to_string(f) + " has unknown label " +
                       std::to_string(label));
    }
    mesh.labels[f] = static_cast<SurfaceLabel>(label);
    p += kFaceRecordBytes;
  }
  return mesh;
}

}  // namespace mineloop
