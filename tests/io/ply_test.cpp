// PLY writers, checked by reading the files back with the navspace reader and, for the parts the
// reader ignores (colours, faces), with a small independent parser here.
#include "navspace/io/ply.h"

#include "io/io_test_util.h"
#include "navspace/core/error.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/pcd.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include "random_draws.h"

namespace navspace {
namespace {

using test::Join;
using test::TestDir;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Splits a PLY into header text and body bytes.
void SplitPly(const std::string& data, std::string* header, std::string* body) {
  const std::string marker = "end_header\n";
  const std::size_t at = data.find(marker);
  ASSERT_NE(at, std::string::npos);
  *header = data.substr(0, at + marker.size());
  *body = data.substr(at + marker.size());
}

template <typename T>
T ReadLittle(const std::string& body, std::size_t offset) {
  T v;
  std::memcpy(&v, body.data() + offset, sizeof(T));  // the test hosts are little-endian
  return v;
}

Points RandomPoints(int n, unsigned seed, double offset) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-100, 100);
  Points pts;
  for (int i = 0; i < n; ++i) {
    const Vec3 r = test::Draw3(u, rng);
    pts.emplace_back(offset + r.x(), offset + r.y(), r.z() / 3.0);
  }
  return pts;
}

TEST(PlyWriter, BinaryAndAsciiRoundTripExactlyFarFromTheOrigin) {
  const std::string dir = TestDir();
  // 1e6 offsets: float32 would keep only ~0.06 m here; double keeps every bit.
  const Points pts = RandomPoints(500, 1, 1e6);
  for (bool binary : {true, false}) {
    const std::string path = Join(dir, binary ? "bin.ply" : "ascii.ply");
    WritePlyPoints(path, pts, nullptr, binary);
    const MapPoints m = ReadMapPoints(path);
    ASSERT_EQ(m.points.size(), pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      ASSERT_EQ(m.points[i], pts[i]) << path << " point " << i;
  }
  std::string header, body;
  SplitPly(Slurp(Join(dir, "bin.ply")), &header, &body);
  EXPECT_NE(header.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(header.find("property double x\nproperty double y\nproperty double z\n"),
            std::string::npos);
  EXPECT_EQ(body.size(), pts.size() * 24);
}

// PCD written by navspace reads back bit for bit, far from the origin too.
TEST(PcdWriter, RoundTripsExactly) {
  const std::string dir = TestDir();
  const Points pts = RandomPoints(300, 2, 1e6);
  const std::string path = Join(dir, "cloud.pcd");
  WritePcdPoints(path, pts);
  const MapPoints m = ReadMapPoints(path);
  ASSERT_EQ(m.points.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(m.points[i], pts[i]) << "point " << i;
  EXPECT_NE(Slurp(path).find("FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\n"), std::string::npos);
  Points bad = pts;
  bad[4].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(WritePcdPoints(Join(dir, "bad.pcd"), bad), InputError);
  EXPECT_FALSE(std::filesystem::exists(Join(dir, "bad.pcd")));
}

TEST(PlyWriter, ColoursAreWrittenPerVertex) {
  const std::string dir = TestDir();
  const Points pts = {Vec3(1, 2, 3), Vec3(-4, 5.5, 6)};
  const std::vector<std::array<uint8_t, 3>> colors = {{255, 0, 7}, {1, 128, 254}};
  const std::string path = Join(dir, "c.ply");
  WritePlyPoints(path, pts, &colors);
  std::string header, body;
  SplitPly(Slurp(path), &header, &body);
  EXPECT_NE(header.find("element vertex 2\n"), std::string::npos);
  EXPECT_NE(header.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"),
            std::string::npos);
  ASSERT_EQ(body.size(), 2u * 27u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(ReadLittle<double>(body, 27 * i + 8), pts[i].y());
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(static_cast<uint8_t>(body[27 * i + 24 + c]), colors[i][c]);
  }
  EXPECT_EQ(ReadMapPoints(path).points, pts);  // the reader skips the colours

  const std::string ascii = Join(dir, "c_ascii.ply");
  WritePlyPoints(ascii, pts, &colors, false);
  SplitPly(Slurp(ascii), &header, &body);
  EXPECT_EQ(body, "1 2 3 255 0 7\n-4 5.5 6 1 128 254\n");
}

TEST(PlyWriter, MeshHasVerticesAndTriangles) {
  const std::string dir = TestDir();
  // A tetrahedron.
  const Points v = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const std::vector<std::array<int, 3>> tri = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const std::vector<std::array<uint8_t, 3>> colors(4, {10, 20, 30});
  const std::string path = Join(dir, "mesh.ply");
  WritePlyMesh(path, v, tri, &colors);
  std::string header, body;
  SplitPly(Slurp(path), &header, &body);
  EXPECT_NE(header.find("element vertex 4\n"), std::string::npos);
  EXPECT_NE(header.find("element face 4\nproperty list uchar int vertex_indices\n"),
            std::string::npos);
  ASSERT_EQ(body.size(), 4u * 27u + 4u * 13u);
  const std::size_t faces = 4 * 27;
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(body[faces + 13 * t], 3);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(ReadLittle<std::int32_t>(body, faces + 13 * t + 1 + 4 * k), tri[t][k]);
  }
  EXPECT_EQ(ReadMapPoints(path).points, v);  // faces after the vertices are ignored by the reader

  WritePlyMesh(Join(dir, "plain.ply"), v, tri);
  SplitPly(Slurp(Join(dir, "plain.ply")), &header, &body);
  EXPECT_EQ(header.find("red"), std::string::npos);
  EXPECT_EQ(body.size(), 4u * 24u + 4u * 13u);
}

TEST(PlyWriter, BadArgumentsThrowAndLeaveNoFile) {
  const std::string dir = TestDir();
  const Points pts = {Vec3(1, 2, 3), Vec3(4, 5, 6)};
  const std::vector<std::array<uint8_t, 3>> one_color = {{1, 2, 3}};
  const std::string path = Join(dir, "out.ply");
  NAVSPACE_EXPECT_THROW_MESSAGE(WritePlyPoints(path, pts, &one_color), InputError,
                                "out.ply: cannot write PLY: 1 colours for 2 points");
  const Points with_nan = {Vec3(1, 2, 3), Vec3(4, std::nan(""), 6)};
  NAVSPACE_EXPECT_THROW_MESSAGE(WritePlyPoints(path, with_nan), InputError,
                                "out.ply: cannot write PLY: point 1 is not finite");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      WritePlyMesh(path, pts, {{0, 1, 2}}), InputError,
      "out.ply: cannot write PLY mesh: triangle 0 has index 2, valid range is \\[0, 2\\)");
  NAVSPACE_EXPECT_THROW_MESSAGE(WritePlyMesh(path, pts, {{0, -1, 1}}), InputError,
                                "triangle 0 has index -1");
  const std::string nowhere = Join(Join(dir, "missing_folder"), "out.ply");
  NAVSPACE_EXPECT_THROW_MESSAGE(WritePlyPoints(nowhere, pts), OutputError,
                                "missing_folder.* does not exist");
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(PlyWriter, EmptyCloudIsAValidFileTheReaderRejects) {
  const std::string dir = TestDir();
  const std::string path = Join(dir, "empty.ply");
  WritePlyPoints(path, {});
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(path), InputError, "empty.ply:4: no points");
}

}  // namespace
}  // namespace navspace
