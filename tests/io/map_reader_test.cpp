#include "navspace/io/map_reader.h"

#include "io/io_test_util.h"
#include "io/pcd_internal.h"
#include "navspace/core/error.h"
#include "navspace/io/trajectory_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace navspace {
namespace {

using test::AppendBytes;
using test::Escaped;
using test::Join;
using test::TestDir;
using test::WriteFile;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Format names

TEST(PointFormatNames, RoundTripAndCaseInsensitive) {
  for (PointFormat f : {PointFormat::kAuto, PointFormat::kPly, PointFormat::kPcd, PointFormat::kXyz,
                        PointFormat::kOrbSlam, PointFormat::kBal, PointFormat::kColmap}) {
    EXPECT_EQ(ParsePointFormat(ToString(f)), f) << ToString(f);
  }
  EXPECT_EQ(ParsePointFormat("PLY"), PointFormat::kPly);
  EXPECT_EQ(ParsePointFormat("OrbSlam"), PointFormat::kOrbSlam);
  EXPECT_STREQ(ToString(PointFormat::kOrbSlam), "orbslam");
}

TEST(PointFormatNames, UnknownNameListsValidNames) {
  NAVSPACE_EXPECT_THROW_MESSAGE(ParsePointFormat("las"), OptionError,
                                "point_format = 'las'.*auto, ply, pcd, xyz, orbslam, bal, colmap");
  NAVSPACE_EXPECT_THROW_MESSAGE(ParsePointFormat(""), OptionError, "point_format = ''");
}

// ---------------------------------------------------------------------------------------------
// PLY

// Hand-written ascii PLY: properties in an unusual order, extra properties (colour, normal, a
// list), an element before the vertices and faces after them.
TEST(PlyReader, AsciiAnyPropertyOrderExtraPropertiesAndElements) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "a.ply"),
                                     "ply\n"
                                     "format ascii 1.0\n"
                                     "comment made by hand\n"
                                     "element camera 1\n"
                                     "property float view_x\n"
                                     "property list uchar int ids\n"
                                     "element vertex 3\n"
                                     "property double z\n"
                                     "property uchar red\n"
                                     "property float x\n"
                                     "property list uchar float extra\n"
                                     "property double y\n"
                                     "property float nx\n"
                                     "element face 1\n"
                                     "property list uchar int vertex_indices\n"
                                     "end_header\n"
                                     "7.5 2 10 11\n"
                                     "3 255 1 0 2 0.25\n"
                                     "-2.5e-3 0 0.5 2 9 9 1000000.125 0\n"
                                     "\n"
                                     "6 17 -4 1 8 -0.75 1\n"
                                     "3 0 1 2\n");  // the face: not read
  const MapPoints m = ReadMapPoints(path, PointFormat::kPly);
  ASSERT_EQ(m.points.size(), 3u);
  EXPECT_EQ(m.points[0], Vec3(1, 2, 3));
  EXPECT_EQ(m.points[1], Vec3(0.5, 1000000.125, -2.5e-3));
  EXPECT_EQ(m.points[2], Vec3(-4, -0.75, 6));
  EXPECT_TRUE(m.observations.empty());
}

// The same float vertices in both binary byte orders, with a list property in the vertex element
// and an element before it, built byte by byte.
std::string BinaryPly(bool big_endian, int vertices_written) {
  std::string s = "ply\nformat ";
  s += big_endian ? "binary_big_endian" : "binary_little_endian";
  s += " 1.0\nelement extra 2\nproperty short a\n"
       "element vertex 2\nproperty float y\nproperty list uchar ushort idx\nproperty float x\n"
       "property double z\nproperty uchar alpha\nend_header\n";
  AppendBytes<std::int16_t>(&s, 7, big_endian);
  AppendBytes<std::int16_t>(&s, -7, big_endian);
  const float ys[2] = {2.5f, -1.0f};
  const float xs[2] = {0.125f, 3.0f};
  const double zs[2] = {1e-3, 123456.789};
  for (int i = 0; i < vertices_written; ++i) {
    AppendBytes<float>(&s, ys[i], big_endian);
    AppendBytes<std::uint8_t>(&s, static_cast<std::uint8_t>(i + 1), big_endian);
    for (int k = 0; k <= i; ++k) AppendBytes<std::uint16_t>(&s, 500, big_endian);
    AppendBytes<float>(&s, xs[i], big_endian);
    AppendBytes<double>(&s, zs[i], big_endian);
    AppendBytes<std::uint8_t>(&s, 200, big_endian);
  }
  return s;
}

TEST(PlyReader, BinaryLittleAndBigEndian) {
  const std::string dir = TestDir();
  for (bool big : {false, true}) {
    const std::string path =
        WriteFile(Join(dir, big ? "big.ply" : "little.ply"), BinaryPly(big, 2));
    const MapPoints m = ReadMapPoints(path);
    ASSERT_EQ(m.points.size(), 2u) << path;
    EXPECT_EQ(m.points[0], Vec3(0.125, 2.5, 1e-3)) << path;
    EXPECT_EQ(m.points[1], Vec3(3.0, -1.0, 123456.789)) << path;
  }
}

TEST(PlyReader, TruncatedBinaryIsAnError) {
  const std::string dir = TestDir();
  const std::string full = BinaryPly(false, 2);
  const std::string one = WriteFile(Join(dir, "one.ply"), BinaryPly(false, 1));
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(one), InputError,
      Escaped(one) + ":5: truncated binary PLY: element 'vertex' declares 2 entries");
  // Cut inside the last vertex's last byte.
  const std::string cut = WriteFile(Join(dir, "cut.ply"), full.substr(0, full.size() - 1));
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(cut), InputError, "cut.ply: truncated binary PLY");
}

// Hostile headers: a huge element without properties is skipped at no cost, one with properties
// is checked against the bytes left before any work; names twice, and data beyond the declared
// vertices, are errors.
TEST(PlyReader, DeclaredCountsAreCheckedAgainstTheFile) {
  const std::string dir = TestDir();
  const std::string vertices =
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  std::string body;
  for (float v : {1.f, 2.f, 3.f, 4.f, 5.f, 6.f}) AppendBytes<float>(&body, v);
  const std::string head = "ply\nformat binary_little_endian 1.0\n";
  const MapPoints skipped = ReadMapPoints(WriteFile(
      Join(dir, "junk.ply"), head + "element junk 9000000000000000000\n" + vertices + body));
  ASSERT_EQ(skipped.points.size(), 2u);
  EXPECT_EQ(skipped.points[1], Vec3(4, 5, 6));
  const std::string huge =
      WriteFile(Join(dir, "huge.ply"),
                head + "element junk 9000000000000000000\nproperty uchar a\n" + vertices + body);
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(huge), InputError,
      "huge.ply:3: truncated binary PLY: element 'junk' declares 9000000000000000000 entries");
  const std::string twice =
      WriteFile(Join(dir, "twice.ply"),
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
                "property float y\nproperty float z\nend_header\n1 2 3 4\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(twice), InputError,
                                "twice.ply:5: property 'x' appears twice");
  const std::string more =
      WriteFile(Join(dir, "more.ply"),
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n1 2 3\n4 5 6\n\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(more), InputError,
                                "more.ply:9: more data lines than the 1 vertices");
  const std::string extra = WriteFile(Join(dir, "extra.ply"), head + vertices + body + body);
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(extra), InputError,
                                "extra.ply: 24 bytes after the 2 vertices");
  EXPECT_EQ(ReadMapPoints(WriteFile(Join(dir, "newline.ply"), head + vertices + body + "\n"))
                .points.size(),
            2u);
}

TEST(PlyReader, HeaderErrorsNameFileAndLine) {
  const std::string dir = TestDir();
  const auto ply = [&](const std::string& name, const std::string& text) {
    return WriteFile(Join(dir, name), text);
  };
  const std::string no_end =
      ply("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_end), InputError, "no_end.ply:4: .*end_header");

  const std::string zero = ply("zero.ply",
                               "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                               "property float y\nproperty float z\nend_header\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(zero), InputError, "zero.ply:3: no points");

  const std::string header_only =
      ply("header_only.ply",
          "ply\nformat binary_little_endian 1.0\nelement vertex 5\n"
          "property float x\nproperty float y\nproperty float z\nend_header\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(header_only), InputError,
      "header_only.ply:3: truncated binary PLY: element 'vertex' declares 5 entries");

  const std::string no_y =
      ply("no_y.ply",
          "ply\nformat ascii 1.0\ncomment c\nelement vertex 1\nproperty float x\n"
          "property float z\nend_header\n1 2\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_y), InputError, "no_y.ply:4: .*lacks.*x, y, z");

  const std::string int_x = ply("int_x.ply",
                                "ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\n"
                                "property float y\nproperty float z\nend_header\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(int_x), InputError,
                                "int_x.ply:3: .*'x' has type int; expected float or double");

  const std::string bad_format =
      ply("bad_format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(bad_format), InputError,
                                "bad_format.ply:2: unknown PLY format");

  const std::string bad_type = ply(
      "bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(bad_type), InputError,
                                "bad_type.ply:4: unknown property type 'float128'");

  const std::string keyword =
      ply("keyword.ply", "ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(keyword), InputError,
                                "keyword.ply:3: unknown PLY header keyword 'elemnt'");

  const std::string not_ply = ply("not.ply", "PLY?\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(not_ply), InputError, "not.ply:1: not a PLY file");

  const std::string empty = ply("empty.ply", "");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(empty), InputError, "empty.ply: empty file");

  const std::string no_vertex =
      ply("no_vertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_vertex), InputError,
                                "no_vertex.ply: PLY file has no 'vertex' element");
}

// Counts come from the file: absurd ones must fail fast as truncation, not allocate or hang.
TEST(Readers, HugeDeclaredCountsFailFast) {
  const std::string dir = TestDir();
  const std::string ply =
      WriteFile(Join(dir, "huge.ply"),
                "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000000\n"
                "property double x\nproperty double y\nproperty double z\nend_header\n0123456789");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(ply), InputError,
      "huge.ply:3: truncated binary PLY: element 'vertex' declares 4000000000000 entries");
  const std::string bal =
      WriteFile(Join(dir, "huge_bal.txt"), "1 1999999999 1999999999\n0 0 1 2\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(bal, PointFormat::kBal), InputError,
      "huge_bal.txt:2: truncated BAL file: it ends before observation 1 camera index");
  const std::string pcd =
      WriteFile(Join(dir, "huge.pcd"),
                "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3000000000\nHEIGHT 1000\n"
                "DATA binary\n0123");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(pcd), InputError, "huge.pcd: truncated binary PCD");
}

TEST(PlyReader, AsciiBodyErrorsNameTheLine) {
  const std::string dir = TestDir();
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
      "z\nend_header\n";
  const std::string nan = WriteFile(Join(dir, "nan.ply"), header + "1 2 3\n4 nan 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(nan), InputError,
                                "nan.ply:9: property 'y': non-finite value 'nan'");
  const std::string inf = WriteFile(Join(dir, "inf.ply"), header + "1 2 -inf\n4 5 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(inf), InputError,
                                "inf.ply:8: property 'z': non-finite");
  const std::string word = WriteFile(Join(dir, "word.ply"), header + "1 2 3\nfour 5 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(word), InputError,
                                "word.ply:9: property 'x': non-numeric token 'four'");
  const std::string few = WriteFile(Join(dir, "few.ply"), header + "1 2\n4 5 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(few), InputError,
                                "few.ply:8: vertex 0: too few values");
  const std::string many = WriteFile(Join(dir, "many.ply"), header + "1 2 3 4\n4 5 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(many), InputError,
                                "many.ply:8: vertex 0 has 4 values, expected 3");
  const std::string short_file = WriteFile(Join(dir, "short.ply"), header + "1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(short_file), InputError,
                                "short.ply:8: truncated PLY.*1 of 2 vertex");
}

TEST(PlyReader, BinaryNonFiniteIsAnError) {
  const std::string dir = TestDir();
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  for (double v : {1.0, 2.0, 3.0, 4.0, std::nan(""), 6.0}) AppendBytes<double>(&s, v);
  const std::string path = WriteFile(Join(dir, "nan.ply"), s);
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(path), InputError,
                                "nan.ply: vertex 1: non-finite coordinate");
}

// ---------------------------------------------------------------------------------------------
// Plain xyz

TEST(XyzReader, CommentsBlankLinesSeparatorsAndExtraColumns) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "pts.txt"),
                                     "# x y z r g b\n"
                                     "\n"
                                     "1 2 3\n"
                                     "  -1.5e2\t0.25 +7 255 0 0\r\n"
                                     "4,5,6\n"
                                     "   # indented comment\n"
                                     "7, 8 ,9   # trailing comment\n");
  const MapPoints m = ReadMapPoints(path, PointFormat::kXyz);
  ASSERT_EQ(m.points.size(), 4u);
  EXPECT_EQ(m.points[0], Vec3(1, 2, 3));
  EXPECT_EQ(m.points[1], Vec3(-150, 0.25, 7));
  EXPECT_EQ(m.points[2], Vec3(4, 5, 6));
  EXPECT_EQ(m.points[3], Vec3(7, 8, 9));
  EXPECT_TRUE(m.observations.empty());
}

// Lines end at "\n", "\r\n" or a lone "\r", mixed in one file; a file with lone "\r" only
// (longer than the prefix format detection reads) reads whole, by auto detection too.
TEST(XyzReader, EveryLineEnding) {
  const std::string dir = TestDir();
  const MapPoints mixed =
      ReadMapPoints(WriteFile(Join(dir, "mixed.txt"), "0 0 0\n1 1 1\r\n2 2 2\r3 3 3\r\r4 4 4"),
                    PointFormat::kXyz);
  ASSERT_EQ(mixed.points.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(mixed.points[i], Vec3::Constant(i)) << i;
  std::string cr_only;
  for (int i = 0; i < 6000; ++i) cr_only += std::to_string(i) + " 0.5 -0.25\r";
  const std::string path = WriteFile(Join(dir, "cr_only.xyz"), cr_only);
  for (PointFormat f : {PointFormat::kXyz, PointFormat::kAuto}) {
    const MapPoints m = ReadMapPoints(path, f);
    ASSERT_EQ(m.points.size(), 6000u);
    EXPECT_EQ(m.points.back(), Vec3(5999, 0.5, -0.25));
  }
  // Line numbers count lone "\r" too.
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(WriteFile(Join(dir, "bad.xyz"), "1 2 3\r4 5 6\r7 x 9\r"), PointFormat::kXyz),
      InputError, ":3:");
}

// An ORB-SLAM dump with its lines out of time order has the dump's structure: an error saying
// so, not 3 points per line read as xyz.
TEST(OrbSlamReader, LinesOutOfTimeOrderAreNamedNotReadAsXyz) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "MapPoints.txt"),
                                     "2.0 1 2 3 4 5 6 7 8 9\n"
                                     "1.0 1 2 3 4 5 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(path), InputError,
                                "timestamps decrease at data line 2");
  EXPECT_EQ(ReadMapPoints(path, PointFormat::kXyz).points.size(), 2u);  // explicit xyz still reads
}

// Writes values with 17 significant digits and checks they come back bit for bit.
TEST(XyzReader, ExactRoundTripOfFullPrecisionValues) {
  const std::string dir = TestDir();
  const Points truth = {Vec3(0.1, -1.0 / 3.0, 1e6 + 1.0 / 7.0),
                        Vec3(5e-324, 1.7976931348623157e308, -0.0)};
  std::string text;
  char buf[128];
  for (const Vec3& p : truth) {
    std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    text += buf;
  }
  const MapPoints m = ReadMapPoints(WriteFile(Join(dir, "p.xyz"), text), PointFormat::kXyz);
  ASSERT_EQ(m.points.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_EQ(m.points[i], truth[i]) << i;
}

// A control byte after the first 64 KiB (the rest is checked in blocks): named with its line
// wherever it falls, at a block's first or last byte or the file's last; DEL (0x7f) too, while
// tabs and carriage returns are text.
TEST(XyzReader, ControlByteAnywhereNamedWithItsLine) {
  const std::string dir = TestDir();
  const std::string line = "1.25\t2.5\r\n";  // 10 bytes
  std::string body;
  while (body.size() < (200u << 10)) body += line;
  body += "7\n";  // the last block a part of one
  for (const std::size_t at :
       {std::size_t{65536}, std::size_t{65536 + 4095}, std::size_t{65536 + 4096},
        std::size_t{131072 + 17}, body.size() - 1}) {
    for (const char byte : {'\x01', '\x7f'}) {
      std::string text = body;
      text[at] = byte;
      const std::string path = WriteFile(Join(dir, "ctl.xyz"), text);
      const long line_number =
          1 + static_cast<long>(std::count(text.begin(), text.begin() + at, '\n'));
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02x", static_cast<unsigned char>(byte));
      NAVSPACE_EXPECT_THROW_MESSAGE(
          ReadMapPoints(path, PointFormat::kXyz), InputError,
          "ctl.xyz:" + std::to_string(line_number) + ": control byte " + hex);
    }
  }
}

TEST(XyzReader, BadInputNamesFileLineAndColumn) {
  const std::string dir = TestDir();
  const std::string two = WriteFile(Join(dir, "two.txt"), "1 2 3\n# c\n4 5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(two, PointFormat::kXyz), InputError,
      Escaped(two) + ":3: expected at least 3 numbers \\(x y z\\), found 2");
  const std::string word = WriteFile(Join(dir, "word.txt"), "1 2 3\n4 five 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(word, PointFormat::kXyz), InputError,
                                "word.txt:2: column 2: non-numeric token 'five'");
  const std::string nan = WriteFile(Join(dir, "nan.txt"), "1 2 NaN\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(nan, PointFormat::kXyz), InputError,
                                "nan.txt:1: column 3: non-finite value 'NaN'");
  const std::string inf = WriteFile(Join(dir, "inf.txt"), "1 2 3\n\n-inf 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(inf, PointFormat::kXyz), InputError,
                                "inf.txt:3: column 1: non-finite value '-inf'");
  const std::string huge = WriteFile(Join(dir, "huge.txt"), "1 2 1e999\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(huge, PointFormat::kXyz), InputError,
                                "huge.txt:1: column 3: non-finite value '1e999'");
  const std::string glued = WriteFile(Join(dir, "glued.txt"), "1 2 3.0.0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(glued, PointFormat::kXyz), InputError,
                                "glued.txt:1: column 3: non-numeric token '3.0.0'");
  const std::string empty = WriteFile(Join(dir, "empty.txt"), "");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(empty, PointFormat::kXyz), InputError,
                                "empty.txt: no points");
  const std::string comments = WriteFile(Join(dir, "comments.txt"), "# only\n\n# comments\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(comments, PointFormat::kXyz), InputError,
                                "comments.txt: no points");
}

TEST(Readers, MissingFileAndFolderAreErrors) {
  const std::string dir = TestDir();
  const std::string missing = Join(dir, "missing.xyz");
  for (PointFormat f : {PointFormat::kAuto, PointFormat::kPly, PointFormat::kPcd, PointFormat::kXyz,
                        PointFormat::kOrbSlam, PointFormat::kBal, PointFormat::kColmap}) {
    NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(missing, f), InputError,
                                  Escaped(missing) + ": cannot open file: No such file");
  }
  for (TrajectoryFormat f :
       {TrajectoryFormat::kAuto, TrajectoryFormat::kTum, TrajectoryFormat::kKitti,
        TrajectoryFormat::kXyz, TrajectoryFormat::kColmap, TrajectoryFormat::kBal}) {
    NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(missing, f), InputError,
                                  Escaped(missing) + ": cannot open file: No such file");
  }
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(dir, PointFormat::kXyz), InputError,
                                "is a directory");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(dir), InputError,
                                "folder without a COLMAP points3D.txt");
}

// ---------------------------------------------------------------------------------------------
// ORB-SLAM map points per keyframe

TEST(OrbSlamReader, DeduplicatesTriplesAndRecordsObservations) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "MapPoints.txt"),
                                     "# comment lines do not count as keyframes\n"
                                     "100.0 1 2 3  4 5 6\n"
                                     "100.5 4 5 6  7 8 9  1 2 3\n"
                                     "\n"
                                     "101.0\n"  // a keyframe that lists no point
                                     "101.5 -0 0 0  7 8 9.000001  0 0 0\n");
  const MapPoints m = ReadMapPoints(path, PointFormat::kOrbSlam);
  const Points expected_points = {Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(7, 8, 9), Vec3(0, 0, 0),
                                  Vec3(7, 8, 9.000001)};
  ASSERT_EQ(m.points.size(), expected_points.size());
  for (std::size_t i = 0; i < expected_points.size(); ++i)
    EXPECT_EQ(m.points[i], expected_points[i]) << i;
  // (keyframe line, point): -0 and 0 are the same coordinate.
  const std::vector<std::pair<int, int>> expected_obs = {{0, 0}, {0, 1}, {1, 1}, {1, 2},
                                                         {1, 0}, {3, 3}, {3, 4}, {3, 3}};
  ASSERT_EQ(m.observations.size(), expected_obs.size());
  for (std::size_t i = 0; i < expected_obs.size(); ++i) {
    EXPECT_EQ(m.observations[i].pose, expected_obs[i].first) << i;
    EXPECT_EQ(m.observations[i].point, expected_obs[i].second) << i;
  }
}

TEST(OrbSlamReader, WrongCountNamesLineAndCount) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "bad.txt"), "1 1 2 3\n2 1 2 3 4 5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(path, PointFormat::kOrbSlam), InputError,
                                "bad.txt:2: expected 1 \\+ 3n numbers.*found 6");
  const std::string commas = WriteFile(Join(dir, "commas.txt"), "1 1 2 3\n , ,\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(commas, PointFormat::kOrbSlam), InputError,
                                "commas.txt:2: expected 1 \\+ 3n numbers.*found 0");
  const std::string none = WriteFile(Join(dir, "none.txt"), "1\n2\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(none, PointFormat::kOrbSlam), InputError,
                                "none.txt: no points: 2 keyframe lines");
  const std::string nan = WriteFile(Join(dir, "nan.txt"), "1 1 2 3\n2 1 2 nan\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(nan, PointFormat::kOrbSlam), InputError,
                                "nan.txt:2: column 4: non-finite");
}

// ---------------------------------------------------------------------------------------------
// BAL

// Three cameras on the line y = 1, z = -3, listed out of path order:
//
//     cam2 (x=-12) ------ cam0 (x=-2) ---------- cam1 (x=8)
//
// cam0: r = (0, 0, pi/2) so R = Rz(90deg), t = (1, 2, 3): c = -R^T t = -(2, -1, 3) = (-2, 1, -3).
// cam1, cam2: r = 0, c = -t.
// Path order is cam2, cam0, cam1 or its reverse; the first pose gets the smaller file index of the
// two ends, so the trajectory is cam1, cam0, cam2.
std::string SmallBal() {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", kPi / 2);
  return std::string("3 4 5\n\n") +  // a blank line after the header, as in dubrovnik-3-7
         "0 0  -10.5 20.25\n"
         "1 1  1 2\n"
         "2 2  3 4\n"
         "0 2  5 6\n"
         "1 3  7 8\n"
         "0\n0\n" +
         buf +
         "\n1\n2\n3\n500\n0\n0\n"        // cam0, one number per line
         "0 0 0 -8 -1 3 400 0.1 0.01\n"  // cam1 on one line
         "0 0 0\n12 -1 3\n300 0 0\n"     // cam2
         "1 2 3\n"
         "4.5\n-5\n6e1\n"
         "7 8 9\n"
         "-1 -2 -3\n";
}

TEST(BalReader, PointsObservationsAndCamerasInPathOrder) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "problem.txt"), SmallBal());
  const MapPoints m = ReadMapPoints(path, PointFormat::kBal);
  ASSERT_EQ(m.points.size(), 4u);
  EXPECT_EQ(m.points[0], Vec3(1, 2, 3));
  EXPECT_EQ(m.points[1], Vec3(4.5, -5, 60));
  EXPECT_EQ(m.points[3], Vec3(-1, -2, -3));
  // File camera -> path index: cam1 -> 0, cam0 -> 1, cam2 -> 2.
  const std::vector<std::pair<int, int>> expected_obs = {{1, 0}, {0, 1}, {2, 2}, {1, 2}, {0, 3}};
  ASSERT_EQ(m.observations.size(), expected_obs.size());
  for (std::size_t i = 0; i < expected_obs.size(); ++i) {
    EXPECT_EQ(m.observations[i].pose, expected_obs[i].first) << i;
    EXPECT_EQ(m.observations[i].point, expected_obs[i].second) << i;
  }

  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kBal);
  ASSERT_EQ(t.size(), 3u);
  constexpr double kTol = 1e-12;
  EXPECT_TRUE(t[0].position.isApprox(Vec3(8, 1, -3), kTol)) << t[0].position.transpose();
  EXPECT_LT((t[1].position - Vec3(-2, 1, -3)).norm(), kTol) << t[1].position.transpose();
  EXPECT_TRUE(t[2].position.isApprox(Vec3(-12, 1, -3), kTol)) << t[2].position.transpose();
  for (const Pose& p : t) {
    EXPECT_TRUE(p.has_orientation);
    EXPECT_TRUE(std::isnan(p.timestamp));
    EXPECT_NEAR(p.orientation.norm(), 1.0, 1e-15);
  }
  // orientation = R^T F with R = Rz(90deg) and F = diag(1, -1, -1) (BAL's camera frame to the
  // shared x right, y down, z forward body frame): the camera's x axis points along -y of the map,
  // its y axis (down in the image) along -x, its viewing axis z along -z.
  EXPECT_LT((t[1].orientation * Vec3::UnitX() - Vec3(0, -1, 0)).norm(), kTol);
  EXPECT_LT((t[1].orientation * Vec3::UnitY() - Vec3(-1, 0, 0)).norm(), kTol);
  EXPECT_LT((t[1].orientation * Vec3::UnitZ() - Vec3(0, 0, -1)).norm(), kTol);
  EXPECT_LT((t[0].orientation * Vec3(0.3, -0.2, 0.9) - Vec3(0.3, 0.2, -0.9)).norm(), kTol);
  // Body-frame coordinates of a map point are F (R X + t), F times the BAL projection's P.
  const Vec3 X(1, 2, 3);
  const Vec3 P_expected = Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()) * X + Vec3(1, 2, 3);
  const Vec3 F(1, -1, -1);
  EXPECT_LT((t[1].orientation.inverse() * (X - t[1].position) - F.cwiseProduct(P_expected)).norm(),
            1e-12);
}

// Points and cameras in one read: the same as the two readers give, in a format found by
// content; a file without poses is refused by name, before anything is built from it.
TEST(BalReader, OneReadGivesWhatTheTwoReadersGive) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "problem_one_read.txt"), SmallBal());
  const MapPoints m = ReadMapPoints(path, PointFormat::kBal);
  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kBal);
  for (const PointFormat format : {PointFormat::kAuto, PointFormat::kBal}) {
    test::ExpectSameMapWithPoses(ReadMapWithPoses(path, format), m, t);
  }
  const std::string xyz = WriteFile(Join(dir, "no_poses.xyz"), "1 2 3\n4 5 6\n7 8 9\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapWithPoses(xyz), InputError,
                                "no_poses.xyz: the format 'xyz' holds no poses");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapWithPoses(path, PointFormat::kXyz), InputError,
                                "the format 'xyz' holds no poses");
  // Errors name the token as the two readers do.
  const std::string word =
      WriteFile(Join(dir, "one_read_word.txt"), "1 1 1\n0 0 1 1\n0 0 0 0 0 zero 1 0 0\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapWithPoses(word, PointFormat::kBal), InputError,
                                "one_read_word.txt:3: camera 0 t3: non-numeric token 'zero'");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapWithPoses(Join(dir, "absent.txt")), InputError,
                                "absent.txt");
}

TEST(BalReader, BadInputNamesLineAndReason) {
  const std::string dir = TestDir();
  const std::string good = SmallBal();
  const auto bal = [&](const std::string& name, const std::string& text) {
    return WriteFile(Join(dir, name), text);
  };
  const std::string cam_range = bal("cam_range.txt", "2 1 1\n2 0 1 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(cam_range, PointFormat::kBal), InputError,
      "cam_range.txt:2: observation 0 camera index = 2 is out of range \\[0, 1\\]");
  const std::string pt_range = bal("pt_range.txt", "2 1 2\n0 0 1 1\n1 -1 1 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(pt_range, PointFormat::kBal), InputError,
                                "pt_range.txt:3: observation 1 point index = -1 is out of range");
  const std::string truncated = bal("truncated.txt", good.substr(0, good.rfind("-3")));
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(truncated, PointFormat::kBal), InputError,
                                "truncated.txt:26: truncated BAL file: it ends before point 3 Z");
  const std::string trailing = bal("trailing.txt", good + "\n42\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(trailing, TrajectoryFormat::kBal), InputError,
                                "trailing.txt:28: unexpected data '42'");
  const std::string nan = bal("nan.txt", "1 1 1\n0 0 1 1\n0 0 0 0 0 0 1 0 0\n1 nan 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(nan, PointFormat::kBal), InputError,
                                "nan.txt:4: point 0 Y: non-finite value 'nan'");
  const std::string word = bal("word.txt", "1 1 1\n0 0 1 1\n0 0 0 0 0 zero 1 0 0\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(word, TrajectoryFormat::kBal), InputError,
                                "word.txt:3: camera 0 t3: non-numeric token 'zero'");
  const std::string float_count = bal("float_count.txt", "1 1.5 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(float_count, PointFormat::kBal), InputError,
      "float_count.txt:1: the point count: expected an integer, found '1.5'");
  const std::string no_cams = bal("no_cams.txt", "0 1 0\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_cams, PointFormat::kBal), InputError,
                                "no_cams.txt:1: the camera count = 0 is out of range \\[1,");
  const std::string empty = bal("empty.txt", "\n\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(empty, PointFormat::kBal), InputError,
                                "empty.txt: empty file");
  // A centre -R^T t beyond the doubles (the file's numbers are each finite).
  const std::string far = bal("far.txt", "1 1 0\n0.5 0 0 1.5e308 1.5e308 1.5e308 1 0 0\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(far, TrajectoryFormat::kBal), InputError,
                                "far.txt:2: camera 0: its centre -R\\^T t is not finite");
}

// A rotation vector whose squared norm overflows (found by fuzz_bal): still a rotation, the pose
// finite with a unit orientation (it was NaN).
TEST(BalReader, HugeRotationVectorIsARotation) {
  const std::string path =
      WriteFile(Join(TestDir(), "huge_r.txt"), "1 1 0\n0.2 6e160 0.03 1 2 3 500 0 0\n1 2 3\n");
  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kBal);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_TRUE(t[0].position.allFinite()) << t[0].position.transpose();
  EXPECT_NEAR(t[0].position.norm(), std::sqrt(14.0), 1e-9);  // a rotation keeps |t|
  EXPECT_NEAR(t[0].orientation.norm(), 1.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// COLMAP

// Two images listed with IDs 5 then 2; the trajectory is in IMAGE_ID order (2, 5).
// Image 5: q = (cos 45, 0, 0, sin 45) = Rz(90deg) world-to-camera, t = (1, 2, 3):
// centre = -R^T t = (-2, 1, -3).
void WriteColmapModel(const std::string& dir, bool with_images) {
  const double h = std::sqrt(0.5);
  char line[256];
  std::snprintf(line, sizeof(line), "5 %.17g 0 0 %.17g 1 2 3 1 b.png\n", h, h);
  if (with_images) {
    WriteFile(Join(dir, "images.txt"),
              std::string("# Image list with two lines of data per image:\n"
                          "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                          "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
                          "# Number of images: 2, mean observations per image: 2\n") +
                  line + "10.5 20.5 7 30 40 -1\n" +
                  "2 1 0 0 0 -4 -5 -6 1 a.png\n"
                  "\n");  // an image without 2-D points has an empty second line
  }
  WriteFile(Join(dir, "points3D.txt"),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "7 1.5 2.5 3.5 255 0 10 0.5 5 0 2 3\n"
            "\n"
            "3 -1 -2 -3 0 0 0 1.25 2 1\n"
            "9 0 0 1e3 1 2 3 0\n");
}

TEST(ColmapReader, PointsWithObservationsAndImagesInIdOrder) {
  const std::string dir = TestDir();
  WriteColmapModel(dir, true);
  const MapPoints m = ReadMapPoints(Join(dir, "points3D.txt"));
  ASSERT_EQ(m.points.size(), 3u);
  EXPECT_EQ(m.points[0], Vec3(1.5, 2.5, 3.5));
  EXPECT_EQ(m.points[1], Vec3(-1, -2, -3));
  EXPECT_EQ(m.points[2], Vec3(0, 0, 1000));
  // Image 2 is pose 0, image 5 is pose 1.
  const std::vector<std::pair<int, int>> expected_obs = {{1, 0}, {0, 0}, {0, 1}};
  ASSERT_EQ(m.observations.size(), expected_obs.size());
  for (std::size_t i = 0; i < expected_obs.size(); ++i) {
    EXPECT_EQ(m.observations[i].pose, expected_obs[i].first) << i;
    EXPECT_EQ(m.observations[i].point, expected_obs[i].second) << i;
  }

  const Trajectory t = ReadTrajectory(Join(dir, "images.txt"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_LT((t[0].position - Vec3(4, 5, 6)).norm(), 1e-12);
  EXPECT_LT((t[1].position - Vec3(-2, 1, -3)).norm(), 1e-12);
  EXPECT_TRUE(t[1].has_orientation);
  EXPECT_LT((t[1].orientation * Vec3::UnitX() - Vec3(0, -1, 0)).norm(), 1e-12);
  // A folder reads the same model.
  EXPECT_EQ(ReadTrajectory(dir).size(), 2u);
  EXPECT_EQ(ReadMapPoints(dir).observations.size(), 3u);
  EXPECT_EQ(DetectPointFormat(dir), PointFormat::kColmap);
  EXPECT_EQ(DetectTrajectoryFormat(dir), TrajectoryFormat::kColmap);
}

TEST(ColmapReader, WithoutImagesObservationsAreEmpty) {
  const std::string dir = TestDir();
  WriteColmapModel(dir, false);
  const MapPoints m = ReadMapPoints(Join(dir, "points3D.txt"), PointFormat::kColmap);
  EXPECT_EQ(m.points.size(), 3u);
  EXPECT_TRUE(m.observations.empty());
}

TEST(ColmapReader, BadInputNamesLine) {
  const std::string dir = TestDir();
  WriteColmapModel(dir, true);
  const std::string points = Join(dir, "points3D.txt");
  WriteFile(points, "# c\n1 0 0 0 1 2 3 0.5 99 0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(points), InputError,
      "points3D.txt:2: track names IMAGE_ID 99, which .*images.txt does not list");
  WriteFile(points, "1 0 0 0 1 2 3 0.5 5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(points), InputError,
                                "points3D.txt:1: point line has 9 fields");
  WriteFile(points, "1 0 0 0 1 2 3 0.5\n1 0 0 1 1 2 3 0.5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(points), InputError,
                                "points3D.txt:2: POINT3D_ID 1 repeats the point of line 1");
  WriteFile(points, "1 0 inf 0 1 2 3 0.5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(points), InputError,
                                "points3D.txt:1: Y: non-finite value 'inf'");
  WriteFile(points, "# nothing\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(points), InputError, "points3D.txt: no points");

  const std::string images = Join(dir, "images.txt");
  WriteFile(images, "1 0 0 0 0 1 2 3 1 a.png\n\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(images), InputError,
                                "images.txt:1: quaternion .* has norm 0");
  WriteFile(images, "1 1 0 0 0 1 2 3 1 a.png\n\n1 1 0 0 0 1 2 3 1 b.png\n\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(images), InputError,
                                "images.txt:3: IMAGE_ID 1 repeats");
  WriteFile(images, "# c\n1 1 0 0 0 1 2 3 a.png\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(images), InputError,
                                "images.txt:2: image line has 9 fields");
  WriteFile(images, "# Image list\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(images), InputError, "images.txt: no poses");
  // A broken images.txt also stops the point reader: observations would be wrong.
  WriteFile(points, "1 0 0 0 1 2 3 0.5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(points), InputError, "images.txt: no poses");
}

// ---------------------------------------------------------------------------------------------
// PCD through PCL

TEST(PcdReader, AsciiWithNanPointsDropped) {
  const std::string dir = TestDir();
  const std::string path =
      WriteFile(Join(dir, "cloud.pcd"),
                "# .PCD v0.7 - Point Cloud Data file format\n"
                "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
                "1 2 3\nnan nan nan\n0.5 -0.25 8\n");
  const internal::PcdReadResult r = internal::ReadPcdPoints(path);
  EXPECT_EQ(r.dropped_nan, 1u);
  const MapPoints m = ReadMapPoints(path);
  ASSERT_EQ(m.points.size(), 2u);
  EXPECT_EQ(m.points[0], Vec3(1, 2, 3));
  EXPECT_EQ(m.points[1], Vec3(0.5, -0.25, 8));
}

// Doubles in a binary PCD keep their precision; other fields (intensity) are skipped.
TEST(PcdReader, BinaryWithDoubleCoordinates) {
  const std::string dir = TestDir();
  std::string s =
      "VERSION 0.7\nFIELDS intensity x y z\nSIZE 4 8 8 8\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  const double v[2][3] = {{1e6 + 0.123456789, -2.5, 1.0 / 3.0}, {0.0, 7.0, -1e-9}};
  for (const auto& p : v) {
    AppendBytes<float>(&s, 0.5f);
    for (double c : p) AppendBytes<double>(&s, c);
  }
  const std::string path = WriteFile(Join(dir, "double.pcd"), s);
  const MapPoints m = ReadMapPoints(path);
  ASSERT_EQ(m.points.size(), 2u);
  EXPECT_EQ(m.points[0], Vec3(v[0][0], v[0][1], v[0][2]));
  EXPECT_EQ(m.points[1], Vec3(v[1][0], v[1][1], v[1][2]));
  // One byte short: a truncation error, not a crash or a short cloud.
  const std::string cut = WriteFile(Join(dir, "cut.pcd"), s.substr(0, s.size() - 1));
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(cut), InputError,
                                "cut.pcd: truncated binary PCD: 55 data bytes, 56 needed");
}

// A multi-value field before x (COUNT 3) in ascii, and an organised 2x2 float32 binary cloud whose
// NaN "no return" pixel is dropped.
TEST(PcdReader, FieldCountsAndOrganisedBinary) {
  const std::string dir = TestDir();
  const std::string ascii =
      WriteFile(Join(dir, "counts.pcd"),
                "FIELDS hist z x y\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 3 1 1 1\n"
                "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                "nan 0 0 3 1 2\n9 9 9 -6 -4 -5\n");
  const MapPoints a = ReadMapPoints(ascii);
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.points[0], Vec3(1, 2, 3));
  EXPECT_EQ(a.points[1], Vec3(-4, -5, -6));

  std::string s =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n";
  const float v[4][3] = {{1, 2, 3}, {NAN, NAN, NAN}, {0.25f, -0.5f, 4}, {7, 8, 9}};
  for (const auto& p : v) {
    for (float c : p) AppendBytes<float>(&s, c);
    AppendBytes<std::uint32_t>(&s, 0xff00ffu);
  }
  const std::string binary = WriteFile(Join(dir, "organised.pcd"), s);
  const internal::PcdReadResult r = internal::ReadPcdPoints(binary);
  EXPECT_EQ(r.dropped_nan, 1u);
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_EQ(r.points[0], Vec3(1, 2, 3));
  EXPECT_EQ(r.points[1], Vec3(0.25, -0.5, 4));
  EXPECT_EQ(r.points[2], Vec3(7, 8, 9));
}

// Hostile headers: a field named twice, counts whose products overflow, a compressed body
// declaring more than the file holds: errors before PCL allocates anything.
TEST(PcdReader, DeclaredSizesAreCheckedAgainstTheFile) {
  const std::string dir = TestDir();
  const auto pcd = [&](const std::string& name, const std::string& text) {
    return WriteFile(Join(dir, name), text);
  };
  const std::string twice =
      pcd("twice.pcd",
          "FIELDS x x y z\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(twice), InputError,
                                "twice.pcd:1: FIELDS names 'x' twice");
  const std::string count =
      pcd("count.pcd",
          "FIELDS x y z w\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1000000000000000000\n"
          "WIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary\n" +
              std::string(300, 'a'));
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(count), InputError,
                                "count.pcd:8: PCD header: the data size overflows");
  std::string compressed =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA "
      "binary_compressed\n";
  AppendBytes<std::uint32_t>(&compressed, 4000000000u);
  AppendBytes<std::uint32_t>(&compressed, 120u);
  compressed += std::string(300, 'z');
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(pcd("lzf.pcd", compressed)), InputError,
                                "lzf.pcd: truncated binary_compressed PCD: 4000000000 compressed "
                                "bytes declared, 300 in the file");
  std::string wrong =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA "
      "binary_compressed\n";
  AppendBytes<std::uint32_t>(&wrong, 10u);
  AppendBytes<std::uint32_t>(&wrong, 4000000000u);
  wrong += std::string(10, 'z');
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadMapPoints(pcd("size.pcd", wrong)), InputError,
      "size.pcd: binary_compressed PCD: 4000000000 uncompressed bytes declared.* need 120");
}

TEST(PcdReader, BadFilesAreErrorsNotCrashes) {
  const std::string dir = TestDir();
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  const auto pcd = [&](const std::string& name, const std::string& text) {
    return WriteFile(Join(dir, name), text);
  };
  const std::string all_nan =
      pcd("nan.pcd", head + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\nnan nan nan\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(all_nan), InputError,
                                "nan.pcd: no points.* 1 of them NaN");
  const std::string inf =
      pcd("inf.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n1 inf 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(inf), InputError,
                                "inf.pcd:11: point 1 has an infinite coordinate");
  // PCL 1.13.0 segfaults on these two (no FIELDS).
  const std::string garbage = pcd("garbage.pcd", "this is not a point cloud\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(garbage), InputError,
                                "garbage.pcd:1: not a PCD header line: unknown keyword 'this'");
  const std::string no_fields =
      pcd("no_fields.pcd", "VERSION 0.7\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_fields), InputError,
                                "no_fields.pcd:4: PCD header has no FIELDS");
  const std::string empty = pcd("empty.pcd", "");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(empty), InputError, "empty.pcd: empty file");
  const std::string no_data = pcd("no_data.pcd", head + "WIDTH 1\nPOINTS 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_data), InputError,
                                "no_data.pcd:7: PCD header has no DATA line");
  const std::string zero = pcd("zero.pcd", head + "WIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(zero), InputError, "zero.pcd:9: no points");
  const std::string no_z =
      pcd("no_z.pcd", "FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(no_z), InputError,
                                "no_z.pcd:1: PCD file has no field 'z'");
  const std::string int_x = pcd(
      "int_x.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE I F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(int_x), InputError,
                                "int_x.pcd:1: PCD field 'x' must be TYPE F");
  const std::string lengths = pcd(
      "lengths.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(lengths), InputError,
                                "lengths.pcd:1: .*different lengths");
  const std::string mismatch =
      pcd("mismatch.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(mismatch), InputError,
                                "mismatch.pcd:9: .*POINTS = 3 but WIDTH \\* HEIGHT = 2");
  // PCL 1.13 only warns about these ascii bodies and returns success.
  const std::string few = pcd("few.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(few), InputError,
                                "few.pcd:10: truncated PCD: 1 of 2 points");
  const std::string many =
      pcd("many.pcd", head + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n4 5 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(many), InputError,
                                "many.pcd:11: more data lines than the header's POINTS = 1");
  const std::string short_line =
      pcd("short_line.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(short_line), InputError,
                                "short_line.pcd:11: point 1 has 2 values, the header declares 3");
  const std::string word =
      pcd("word.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 five 6\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(word), InputError,
                                "word.pcd:11: column 2: non-numeric token 'five'");
  // A compressed block that claims 16 compressed / 32 raw bytes but holds 3.
  std::string compressed_text = head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary_compressed\n";
  AppendBytes<std::uint32_t>(&compressed_text, 16);
  AppendBytes<std::uint32_t>(&compressed_text, 32);
  compressed_text += "abc";
  const std::string compressed = pcd("compressed.pcd", compressed_text);
  EXPECT_THROW(ReadMapPoints(compressed), InputError);
}

// ---------------------------------------------------------------------------------------------
// Detection

TEST(DetectPointFormat, ByExtensionNameAndContent) {
  const std::string dir = TestDir();
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "a.PLY"), "anything")), PointFormat::kPly);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "a.pcd"), "anything")), PointFormat::kPcd);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "points3D.txt"), "1 2 3\n")),
            PointFormat::kColmap);
  // Content sniffing for extensions that do not say.
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "ply.dat"), "ply\nformat ascii 1.0\n")),
            PointFormat::kPly);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "pcd.dat"), "# .PCD v0.7\nVERSION 0.7\n")),
            PointFormat::kPcd);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "pcd2.dat"), "VERSION .7\nFIELDS x y z\n")),
            PointFormat::kPcd);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "model.txt"),
                                        "# 3D point list with one line\n1 0 0 0 1 1 1 0\n")),
            PointFormat::kColmap);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "bal.txt"), SmallBal())), PointFormat::kBal);
  EXPECT_EQ(
      DetectPointFormat(WriteFile(Join(dir, "orb.txt"), "1 1 2 3 4 5 6\n2 1 2 3 4 5 6 7 8 9\n")),
      PointFormat::kOrbSlam);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "orb_unix.txt"),
                                        "1556980323.04 1 2 3 4 5 6\n1556980324.1 1 2 3 4 5 6\n")),
            PointFormat::kOrbSlam);
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "xyz.csv"), "# x,y,z\n1,2,3\n4,5,6\n")),
            PointFormat::kXyz);
  // Seven constant columns without Unix times: xyz with extra columns (normals, curvature).
  EXPECT_EQ(
      DetectPointFormat(WriteFile(Join(dir, "normals.txt"), "1 2 3 0 0 1 0.5\n2 3 4 0 1 0 0.1\n")),
      PointFormat::kXyz);
  // Integers on the first line are not a BAL header when no observation line follows.
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "ints.txt"), "1 2 3\n4 5 6\n")),
            PointFormat::kXyz);
  // A dump's structure (1 + 3k numbers, counts varying) with a decreasing first column: not
  // read as xyz, an error naming the line (a fixed column count stays xyz, below).
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "dec.txt"), "5 1 2 3 4 5 6\n2 1 2 3 4 5 6 7 8 9\n")),
      InputError, "timestamps decrease at data line 2");
  EXPECT_EQ(DetectPointFormat(WriteFile(Join(dir, "dec7.txt"), "5 1 2 3 4 5 6\n2 1 2 3 4 5 6\n")),
            PointFormat::kXyz);
}

TEST(DetectPointFormat, RefusesWhatItCannotTell) {
  const std::string dir = TestDir();
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "two.txt"), "1 2\n3 4\n")), InputError,
      "two.txt: cannot tell .*data line 1 has 2 numbers, fewer than x y z");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "words.txt"), "x y z\n1 2 3\n")), InputError,
      "words.txt:1: column 1: non-numeric token 'x' \\(found while telling");
  NAVSPACE_EXPECT_THROW_MESSAGE(DetectPointFormat(WriteFile(Join(dir, "empty.txt"), "")),
                                InputError, "empty.txt: empty file");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "tum.txt"), "1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n")),
      InputError, "tum.txt: looks like a TUM trajectory");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "kitti.txt"), "1 0 0 5 0 1 0 6 0 0 1 7\n")), InputError,
      "kitti.txt: looks like a KITTI trajectory");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "images.txt"), "1 1 0 0 0 1 2 3 1 a\n\n")), InputError,
      "images.txt: is a COLMAP images.txt");
  // The explicit format overrides detection.
  EXPECT_EQ(ReadMapPoints(Join(dir, "tum.txt"), PointFormat::kXyz).points.size(), 2u);
  // A line that is not numbers: named with its line and column, as the reader would.
  for (const char* bad : {"nan", "inf", "1e400"}) {
    const std::string f =
        WriteFile(Join(dir, "bad.txt"), std::string("0 0 0\n1 1 1\n2 ") + bad + " 2\n3 3 3\n");
    NAVSPACE_EXPECT_THROW_MESSAGE(
        DetectPointFormat(f), InputError,
        std::string("bad.txt:3: column 2: non-finite value '") + bad + "'");
  }
  NAVSPACE_EXPECT_THROW_MESSAGE(DetectPointFormat(WriteFile(Join(dir, "bom.txt"),
                                                            "\xEF\xBB\xBF"
                                                            "0 0 0\n1 1 1\n")),
                                InputError, "bom.txt:1: starts with a UTF-8 byte order mark");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadMapPoints(Join(dir, "bom.txt"), PointFormat::kXyz), InputError,
                                "bom.txt:1: starts with a UTF-8 byte order mark");
  // A BAL problem whose header is broken is not read as xyz (its observation lines have 4 numbers).
  std::string bal = SmallBal();
  const std::string broken = "3 -5 7" + bal.substr(bal.find('\n'));
  NAVSPACE_EXPECT_THROW_MESSAGE(DetectPointFormat(WriteFile(Join(dir, "bal.txt"), broken)),
                                InputError,
                                "bal.txt:1: looks like a BAL problem .* not its header");
  // An xyz file with 4 columns is still xyz.
  EXPECT_EQ(DetectPointFormat(
                WriteFile(Join(dir, "xyzi.txt"), "0 0 1.5 7\n1 2 2.5 8\n3 4 3.5 9\n5 6 4.5 1\n")),
            PointFormat::kXyz);
}

// A first line longer than the sniffed prefix (an ORB-SLAM keyframe seeing thousands of points)
// is read whole before the format is told.
TEST(DetectPointFormat, FirstLineLongerThanThePrefix) {
  const std::string dir = TestDir();
  std::string text;
  for (int k = 0; k < 3; ++k) {
    text += std::to_string(1e9 + k);
    const int n = k == 0 ? 4000 : 10 + k;
    for (int i = 0; i < 3 * n; ++i) text += " " + std::to_string(i * 0.001 + k);
    text += "\n";
  }
  ASSERT_GT(text.find('\n'), 64u * 1024u);
  const std::string f = WriteFile(Join(dir, "orb.txt"), text);
  EXPECT_EQ(DetectPointFormat(f), PointFormat::kOrbSlam);
  EXPECT_EQ(ReadMapPoints(f).observations.size(), 4000u + 11u + 12u);
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectPointFormat(WriteFile(Join(dir, "noline.txt"), std::string(17 << 20, '1'))), InputError,
      "noline.txt:1: no line end in the first 16 MiB");
}

TEST(DetectPointFormat, AutoReadsLikeTheExplicitFormat) {
  const std::string dir = TestDir();
  const std::string bal = WriteFile(Join(dir, "bal.txt"), SmallBal());
  const MapPoints a = ReadMapPoints(bal);
  const MapPoints b = ReadMapPoints(bal, PointFormat::kBal);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.observations.size(), b.observations.size());
  const std::string orb = WriteFile(Join(dir, "orb.txt"), "1 1 2 3 4 5 6\n2 1 2 3 4 5 6 7 8 9\n");
  EXPECT_EQ(ReadMapPoints(orb).points.size(), 3u);
  EXPECT_EQ(ReadMapPoints(orb).observations.size(), 5u);
}

}  // namespace
}  // namespace navspace
