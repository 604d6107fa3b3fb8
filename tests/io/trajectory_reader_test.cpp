#include "navspace/io/trajectory_reader.h"

#include "io/io_test_util.h"
#include "navspace/core/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace navspace {
namespace {

using test::Escaped;
using test::Join;
using test::TestDir;
using test::WriteFile;

constexpr double kTol = 1e-12;

TEST(TrajectoryFormatNames, RoundTripAndUnknownName) {
  for (TrajectoryFormat f :
       {TrajectoryFormat::kAuto, TrajectoryFormat::kTum, TrajectoryFormat::kKitti,
        TrajectoryFormat::kXyz, TrajectoryFormat::kColmap, TrajectoryFormat::kBal}) {
    EXPECT_EQ(ParseTrajectoryFormat(ToString(f)), f) << ToString(f);
  }
  EXPECT_EQ(ParseTrajectoryFormat("KITTI"), TrajectoryFormat::kKitti);
  EXPECT_STREQ(ToString(TrajectoryFormat::kTum), "tum");
  NAVSPACE_EXPECT_THROW_MESSAGE(ParseTrajectoryFormat("euroc"), OptionError,
                                "trajectory_format = 'euroc'.*auto, tum, kitti, xyz, colmap, bal");
}

// ---------------------------------------------------------------------------------------------
// TUM

// Pose 1: q = (qx qy qz qw) = (0, 0, sin 45, cos 45), a rotation of +90 deg about z: the camera's
// x axis points along the map's +y.
TEST(TumReader, ValuesCommentsAndExtraColumns) {
  const std::string dir = TestDir();
  const double h = std::sqrt(0.5);
  char line[256];
  std::snprintf(line, sizeof(line), "1305031102.5 -1 2.5 3e-2 0 0 %.17g %.17g 99 98\n", h, h);
  const std::string path =
      WriteFile(Join(dir, "traj.txt"), std::string("# ground truth trajectory\n"
                                                   "# timestamp tx ty tz qx qy qz qw\n"
                                                   "1305031102.1 1 2 3 0 0 0 1\n") +
                                           "\n" + line +
                                           // |q| = 1.001: within tolerance, normalised.
                                           "1305031103 0 0 0 0 0 0 1.001\n");
  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kTum);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].timestamp, 1305031102.1);
  EXPECT_EQ(t[0].position, Vec3(1, 2, 3));
  EXPECT_TRUE(t[0].has_orientation);
  EXPECT_LT(t[0].orientation.angularDistance(Eigen::Quaterniond::Identity()), kTol);
  EXPECT_EQ(t[1].timestamp, 1305031102.5);
  EXPECT_EQ(t[1].position, Vec3(-1, 2.5, 0.03));
  EXPECT_LT((t[1].orientation * Vec3::UnitX() - Vec3::UnitY()).norm(), kTol);
  EXPECT_LT((t[1].orientation * Vec3::UnitZ() - Vec3::UnitZ()).norm(), kTol);
  EXPECT_NEAR(t[2].orientation.norm(), 1.0, 1e-15);
  EXPECT_EQ(ReadTrajectory(path).size(), 3u);  // detected as TUM
}

// A TUM file with lone "\r" line ends (and one with "\r\n"): every pose, detected as TUM.
TEST(TumReader, EveryLineEnding) {
  const std::string dir = TestDir();
  for (const char* end : {"\r", "\r\n"}) {
    std::string text = std::string("# timestamp tx ty tz qx qy qz qw") + end;
    for (int i = 0; i < 50; ++i)
      text += std::to_string(i) + ".5 " + std::to_string(i) + " 0 0 0 0 0 1" + end;
    const std::string path = WriteFile(Join(dir, "traj.txt"), text);
    for (TrajectoryFormat f : {TrajectoryFormat::kTum, TrajectoryFormat::kAuto}) {
      const Trajectory t = ReadTrajectory(path, f);
      ASSERT_EQ(t.size(), 50u);
      EXPECT_EQ(t.back().position, Vec3(49, 0, 0));
      EXPECT_EQ(t.back().timestamp, 49.5);
    }
  }
}

TEST(TumReader, BadInputNamesLine) {
  const std::string dir = TestDir();
  const auto tum = [&](const std::string& name, const std::string& text) {
    return WriteFile(Join(dir, name), text);
  };
  const std::string seven = tum("seven.txt", "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(seven, TrajectoryFormat::kTum), InputError,
                                Escaped(seven) + ":3: expected at least 8 numbers.*found 7");
  const std::string zero = tum("zero.txt", "1 0 0 0 0 0 0 0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadTrajectory(zero, TrajectoryFormat::kTum), InputError,
      "zero.txt:1: quaternion \\(qw qx qy qz\\) = \\(0 0 0 0\\) has norm 0");
  const std::string big = tum("big.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 1 1 0 0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(big, TrajectoryFormat::kTum), InputError,
                                "big.txt:2: quaternion .*has norm 1.414");
  const std::string off = tum("off.txt", "1 0 0 0 0 0 0 1.01\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(off, TrajectoryFormat::kTum), InputError,
                                "off.txt:1: quaternion .*has norm 1.01, expected 1 within 0.005");
  const std::string nan = tum("nan.txt", "1 0 nan 0 0 0 0 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(nan, TrajectoryFormat::kTum), InputError,
                                "nan.txt:1: column 3: non-finite value 'nan'");
  const std::string inf = tum("inf.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 inf\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(inf, TrajectoryFormat::kTum), InputError,
                                "inf.txt:2: column 8: non-finite value 'inf'");
  const std::string word = tum("word.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 O 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(word, TrajectoryFormat::kTum), InputError,
                                "word.txt:2: column 7: non-numeric token 'O'");
  const std::string empty = tum("empty.txt", "# timestamp tx ty tz qx qy qz qw\n\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(empty, TrajectoryFormat::kTum), InputError,
                                "empty.txt: no poses");
}

// ---------------------------------------------------------------------------------------------
// KITTI

TEST(KittiReader, RowMajorRotationAndTranslation) {
  const std::string dir = TestDir();
  // Row-major [R|t] with R = Rz(90deg) = [0 -1 0; 1 0 0; 0 0 1], t = (4, 5, 6).
  const std::string path = WriteFile(Join(dir, "kitti.txt"),
                                     "1 0 0 0 0 1 0 0 0 0 1 0\n"
                                     "0 -1 0 4 1 0 0 5 0 0 1 6\n"
                                     // Rounded to 4 decimals (a rotation of 0.6 rad about x).
                                     "1 0 0 0 0 0.8253 -0.5646 0 0 0.5646 0.8253 1.5\n");
  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kKitti);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].position, Vec3(4, 5, 6));
  EXPECT_TRUE(t[1].has_orientation);
  EXPECT_TRUE(std::isnan(t[1].timestamp));
  EXPECT_LT((t[1].orientation * Vec3::UnitX() - Vec3::UnitY()).norm(), kTol);
  EXPECT_LT((t[1].orientation * Vec3::UnitY() - (-Vec3::UnitX())).norm(), kTol);
  // The rounded matrix is projected onto the nearest rotation, 0.6 rad about x within rounding.
  const Eigen::AngleAxisd aa(t[2].orientation);
  EXPECT_NEAR(aa.angle(), 0.6, 1e-4);
  EXPECT_LT((aa.axis() - Vec3::UnitX()).norm(), 1e-9);
  EXPECT_EQ(ReadTrajectory(path).size(), 3u);  // detected as KITTI
}

TEST(KittiReader, NonRotationAndWrongCountNameLine) {
  const std::string dir = TestDir();
  const std::string scaled =
      WriteFile(Join(dir, "scaled.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 2 0 0 0 0 2 0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      ReadTrajectory(scaled, TrajectoryFormat::kKitti), InputError,
      Escaped(scaled) + ":2: the 3x3 part is not a rotation: max \\|R\\^T R - I\\| = 3");
  const std::string mirror = WriteFile(Join(dir, "mirror.txt"), "1 0 0 0 0 1 0 0 0 0 -1 0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(mirror, TrajectoryFormat::kKitti), InputError,
                                "mirror.txt:1: the 3x3 part is not a rotation.*det R = -1");
  const std::string eleven = WriteFile(Join(dir, "eleven.txt"), "1 0 0 0 0 1 0 0 0 0 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(eleven, TrajectoryFormat::kKitti), InputError,
                                "eleven.txt:1: expected 12 numbers.*found 11");
  const std::string thirteen = WriteFile(Join(dir, "thirteen.txt"), "1 0 0 0 0 1 0 0 0 0 1 0 0\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(thirteen, TrajectoryFormat::kKitti), InputError,
                                "thirteen.txt:1: expected 12 numbers.*found 13");
  // Detected as KITTI (12 numbers) so that the reader names the bad line.
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(scaled), InputError,
                                "scaled.txt:2: the 3x3 part is not a rotation");
}

// ---------------------------------------------------------------------------------------------
// Plain xyz

TEST(XyzTrajectoryReader, PositionsOnlyFirstThreeNumbers) {
  const std::string dir = TestDir();
  const std::string path =
      WriteFile(Join(dir, "path.xyz"), "# x y z\n0 0 0\n1,0.5,0\n2 1 0.25 17\n");
  const Trajectory t = ReadTrajectory(path, TrajectoryFormat::kXyz);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].position, Vec3(1, 0.5, 0));
  EXPECT_EQ(t[2].position, Vec3(2, 1, 0.25));  // the fourth number is ignored, not a time stamp
  for (const Pose& p : t) {
    EXPECT_FALSE(p.has_orientation);
    EXPECT_TRUE(std::isnan(p.timestamp));
  }
  const std::string bad = WriteFile(Join(dir, "bad.xyz"), "0 0 0\n1 1\n");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(bad, TrajectoryFormat::kXyz), InputError,
                                "bad.xyz:2: expected at least 3 numbers");
  const std::string empty = WriteFile(Join(dir, "empty.xyz"), "");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadTrajectory(empty, TrajectoryFormat::kXyz), InputError,
                                "empty.xyz: no poses");
}

// ---------------------------------------------------------------------------------------------
// Detection

TEST(DetectTrajectoryFormat, ByNameAndContent) {
  const std::string dir = TestDir();
  EXPECT_EQ(DetectTrajectoryFormat(
                WriteFile(Join(dir, "tum.txt"), "# c\n1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1 5 5\n")),
            TrajectoryFormat::kTum);
  EXPECT_EQ(DetectTrajectoryFormat(WriteFile(Join(dir, "kitti.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n")),
            TrajectoryFormat::kKitti);
  // 12 numbers whose columns 5..8 happen to be a unit quaternion (r10 r11 r12 ty = 0 1 0 0):
  // KITTI wins because the 3x3 part is a rotation.
  EXPECT_EQ(
      DetectTrajectoryFormat(WriteFile(Join(dir, "kitti_q.txt"), "1 0 0 5 0 1 0 0 0 0 1 7\n")),
      TrajectoryFormat::kKitti);
  EXPECT_EQ(DetectTrajectoryFormat(WriteFile(Join(dir, "xyz.txt"), "0 0 0\n1 0 0\n")),
            TrajectoryFormat::kXyz);
  EXPECT_EQ(DetectTrajectoryFormat(WriteFile(Join(dir, "images.txt"), "garbage")),
            TrajectoryFormat::kColmap);
  EXPECT_EQ(
      DetectTrajectoryFormat(WriteFile(Join(dir, "model.txt"), "# Image list with two lines\n")),
      TrajectoryFormat::kColmap);
  EXPECT_EQ(DetectTrajectoryFormat(
                WriteFile(Join(dir, "bal.txt"), "1 1 1\n0 0 1 1\n0 0 0 0 0 0 1 0 0\n1 2 3\n")),
            TrajectoryFormat::kBal);
}

TEST(DetectTrajectoryFormat, RefusesWhatItCannotTell) {
  const std::string dir = TestDir();
  NAVSPACE_EXPECT_THROW_MESSAGE(DetectTrajectoryFormat(WriteFile(Join(dir, "a.ply"), "ply\n")),
                                InputError, "a.ply: a .ply file holds points, not a trajectory");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectTrajectoryFormat(WriteFile(Join(dir, "points3D.txt"), "1 2 3\n")), InputError,
      "points3D.txt: is a COLMAP points3D.txt");
  // Time stamp + x y z: four numbers are no known layout (and xyz must not swallow the time stamp).
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectTrajectoryFormat(WriteFile(Join(dir, "txyz.txt"), "0.1 1 2 3\n0.2 1 2 3\n")),
      InputError, "txyz.txt: cannot tell the trajectory format");
  // Eight numbers but no unit quaternion in columns 5..8.
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectTrajectoryFormat(WriteFile(Join(dir, "eight.txt"), "1 2 3 4 5 6 7 8\n")), InputError,
      "eight.txt: cannot tell the trajectory format");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      DetectTrajectoryFormat(WriteFile(Join(dir, "words.txt"), "t x y z\n")), InputError,
      "words.txt:1: column 1: non-numeric token 't' \\(found while telling the trajectory format");
  NAVSPACE_EXPECT_THROW_MESSAGE(DetectTrajectoryFormat(WriteFile(Join(dir, "empty.txt"), "  \n")),
                                InputError, "empty.txt: empty file");
  NAVSPACE_EXPECT_THROW_MESSAGE(DetectTrajectoryFormat(dir), InputError,
                                "folder without a COLMAP images.txt");
  // The explicit format overrides detection.
  EXPECT_EQ(ReadTrajectory(Join(dir, "txyz.txt"), TrajectoryFormat::kXyz)[0].position,
            Vec3(0.1, 1, 2));
}

}  // namespace
}  // namespace navspace
