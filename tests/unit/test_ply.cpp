#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "common/error.hpp"
#include "common/geometry.hpp"
#include "common/ply.hpp"

namespace mineloop {
namespace {

TriMesh sampleMesh() {
  TriMesh m;
  m.vertices = {Eigen::Vector3d(0.1, -2.5, 1e5 / 3.0), Eigen::Vector3d(1.0 / 3.0, 4.0, -0.7),
                Eigen::Vector3d(-123.456, 0.0, 2.0), Eigen::Vector3d(7.25, 8.5, -9.125)};
  m.triangles = {Eigen::Vector3i(0, 2, 1), Eigen::Vector3i(0, 1, 3), Eigen::Vector3i(1, 2, 3),
                 Eigen::Vector3i(0, 3, 2)};
  m.labels = {SurfaceLabel::kFloor, SurfaceLabel::kRoof, SurfaceLabel::kRib,
              SurfaceLabel::kClutter};
  return m;
}

const std::string kHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
    "property float y\nproperty float z\nelement face 4\n"
    "property list uchar int vertex_indices\nproperty uchar label\nend_header\n";

void expectInputError(std::string_view bytes, const std::string& fragment) {
  try {
    decodePly(bytes);
    ADD_FAILURE() << "no InputError, expected one mentioning '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Ply, RoundTripKeepsFloatsIndicesAndLabels) {
  const TriMesh m = sampleMesh();
  const TriMesh back = decodePly(encodePly(m));
  ASSERT_EQ(back.vertices.size(), m.vertices.size());
  for (std::size_t k = 0; k < m.vertices.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(back.vertices[k][c], static_cast<double>(static_cast<float>(m.vertices[k][c])));
      EXPECT_NEAR(back.vertices[k][c], m.vertices[k][c], 1e-7 * (1.0 + std::abs(m.vertices[k][c])));
    }
  }
  ASSERT_EQ(back.triangles.size(), m.triangles.size());
  for (std::size_t k = 0; k < m.triangles.size(); ++k) EXPECT_EQ(back.triangles[k], m.triangles[k]);
  EXPECT_EQ(back.labels, m.labels);
}

TEST(Ply, EncodingIsDeterministicWithTheDocumentedLayout) {
  const std::string a = encodePly(sampleMesh());
  const std::string b = encodePly(sampleMesh());
  EXPECT_EQ(a, b);
  ASSERT_GE(a.size(), kHeader.size());
  EXPECT_EQ(a.substr(0, kHeader.size()), kHeader);
  EXPECT_EQ(a.size(), kHeader.size() + 4 * 12 + 4 * 14);
  // First vertex x = 0.1f, little-endian.
  const float x = 0.1f;
  std::uint32_t bits;
  std::memcpy(&bits, &x, 4);
  const auto* body = reinterpret_cast<const unsigned char*>(a.data()) + kHeader.size();
  EXPECT_EQ(body[0] | body[1] << 8 | body[2] << 16 | static_cast<std::uint32_t>(body[3]) << 24,
            bits);
  // First face: count 3, indices 0 2 1, label 0.
  const unsigned char* face = body + 4 * 12;
  EXPECT_EQ(face[0], 3);
  EXPECT_EQ(face[5], 2);
  EXPECT_EQ(face[9], 1);
  EXPECT_EQ(face[13], 0);
  EXPECT_EQ(face[14 * 3 + 13], 3);  // kClutter
}

TEST(Ply, EmptyMeshRoundTrips) {
  const TriMesh back = decodePly(encodePly(TriMesh{}));
  EXPECT_TRUE(back.vertices.empty());
  EXPECT_TRUE(back.triangles.empty());
}

TEST(Ply, AcceptsDoubleVertexProperties) {
  std::string bytes =
      "ply\r\nformat binary_little_endian 1.0\r\ncomment written by hand\r\nelement vertex 3\r\n"
      "property double x\r\nproperty double y\r\nproperty float z\r\nelement face 1\r\n"
      "property list uchar int vertex_indices\r\nproperty uchar label\r\nend_header\r\n";
  const double xy[3][2] = {{0.1, 0.2}, {1.0 / 3.0, 5.0}, {-7.0, 1e10}};
  const float z[3] = {1.5f, -2.5f, 0.0f};
  auto put = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) bytes.push_back(static_cast<char>(c[k]));  // LE host
  };
  for (int v = 0; v < 3; ++v) {
    put(&xy[v][0], 8);
    put(&xy[v][1], 8);
    put(&z[v], 4);
  }
  const unsigned char count = 3, label = 2;
  const std::int32_t idx[3] = {2, 0, 1};
  put(&count, 1);
  put(idx, 12);
  put(&label, 1);
  const TriMesh m = decodePly(bytes);
  ASSERT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(m.vertices[1].x(), 1.0 / 3.0);  // double precision kept
  EXPECT_EQ(m.vertices[2].y(), 1e10);
  EXPECT_EQ(m.vertices[1].z(), -2.5);
  EXPECT_EQ(m.triangles[0], Eigen::Vector3i(2, 0, 1));
  EXPECT_EQ(m.labels[0], SurfaceLabel::kRib);
}

TEST(Ply, TruncatedBytesThrow) {
  const std::string good = encodePly(sampleMesh());
  expectInputError(std::string_view(good).substr(0, good.size() - 1), "truncated");
  expectInputError(std::string_view(good).substr(0, kHeader.size() + 20), "truncated");
  expectInputError(std::string_view(good).substr(0, kHeader.size() - 5), "end_header");
  expectInputError("", "magic");
  expectInputError(good + "x", "unexpected bytes");
}

TEST(Ply, BadHeaderThrows) {
  const std::string good = encodePly(sampleMesh());
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos);
    return s.replace(at, from.size(), to);
  };
  expectInputError(replaced("ply\n", "plx\n"), "magic");
  expectInputError(replaced("binary_little_endian", "binary_big_endian"), "format");
  expectInputError(replaced("element vertex 4", "element vertex four"), "element count");
  expectInputError(replaced("property float y", "property short y"), "vertex property");
  expectInputError(replaced("property float z", "property float w"), "x, y, z");
  expectInputError(replaced("property uchar label", "property int label"), "face property");
  expectInputError(replaced("element face 4", "element edge 4"), "unexpected element");
}

TEST(Ply, BadIndexOrLabelThrows) {
  const std::string good = encodePly(sampleMesh());
  const std::size_t face1 = kHeader.size() + 4 * 12 + 14;  // second face record
  std::string bad_index = good;
  bad_index[face1 + 5] = 4;  // vertex 4 of 4
  expectInputError(bad_index, "references vertex 4");
  std::string negative = good;
  negative[face1 + 4] = static_cast<char>(0xFF);  // top byte of the first index: negative
  expectInputError(negative, "references vertex");
  std::string bad_label = good;
  bad_label[face1 + 13] = 9;
  expectInputError(bad_label, "unknown label 9");
  std::string quad = good;
  quad[face1] = 4;
  expectInputError(quad, "only triangles");
}

}  // namespace
}  // namespace mineloop
