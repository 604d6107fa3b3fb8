// A reader on arbitrary bytes (NAVSPACE_FUZZ_READER names which one; points_auto and
// trajectory_auto tell the format from the content first). The result must be finite points with
// observations that index them, or poses with finite positions and unit orientations.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.h"
#include "io/bytes_internal.h"
#include "navspace/core/error.h"

namespace {

using navspace::PointFormat;
using navspace::TrajectoryFormat;

void CheckPoints(const navspace::MapPoints& m) {
  NAVSPACE_FUZZ_CHECK(!m.points.empty());
  for (const auto& p : m.points) NAVSPACE_FUZZ_CHECK(p.allFinite());
  for (const auto& o : m.observations) {
    NAVSPACE_FUZZ_CHECK(o.pose >= 0);
    NAVSPACE_FUZZ_CHECK(o.point >= 0 && static_cast<std::size_t>(o.point) < m.points.size());
  }
}

void CheckPoses(const navspace::Trajectory& t) {
  NAVSPACE_FUZZ_CHECK(!t.empty());
  for (const auto& p : t) {
    NAVSPACE_FUZZ_CHECK(p.position.allFinite());
    if (p.has_orientation) NAVSPACE_FUZZ_CHECK(std::abs(p.orientation.norm() - 1.0) < 1e-6);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string_view reader = NAVSPACE_FUZZ_READER;
  // Names without an extension, in a folder that does not exist (COLMAP looks for images.txt
  // beside its points3D.txt): the format is the one asked for, or the content's.
  try {
    if (reader == "ply")
      CheckPoints(navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/in", PointFormat::kPly));
    if (reader == "pcd")
      CheckPoints(navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/in", PointFormat::kPcd));
    if (reader == "xyz")
      CheckPoints(navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/in", PointFormat::kXyz));
    if (reader == "orbslam")
      CheckPoints(
          navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/in", PointFormat::kOrbSlam));
    if (reader == "bal") {
      CheckPoints(navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/in", PointFormat::kBal));
      CheckPoses(
          navspace::internal::ReadTrajectoryFromBytes(bytes, "/fuzz/in", TrajectoryFormat::kBal));
    }
    if (reader == "colmap_points") {
      CheckPoints(navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/points3D.txt",
                                                             PointFormat::kColmap));
    }
    if (reader == "colmap_images") {
      CheckPoses(navspace::internal::ReadTrajectoryFromBytes(bytes, "/fuzz/images.txt",
                                                             TrajectoryFormat::kColmap));
    }
    if (reader == "tum")
      CheckPoses(
          navspace::internal::ReadTrajectoryFromBytes(bytes, "/fuzz/in", TrajectoryFormat::kTum));
    if (reader == "kitti")
      CheckPoses(
          navspace::internal::ReadTrajectoryFromBytes(bytes, "/fuzz/in", TrajectoryFormat::kKitti));
    if (reader == "xyz_trajectory") {
      CheckPoses(
          navspace::internal::ReadTrajectoryFromBytes(bytes, "/fuzz/in", TrajectoryFormat::kXyz));
    }
    if (reader == "points_auto")
      CheckPoints(navspace::internal::ReadMapPointsFromBytes(bytes, "/fuzz/in"));
    if (reader == "trajectory_auto")
      CheckPoses(navspace::internal::ReadTrajectoryFromBytes(bytes, "/fuzz/in"));
  } catch (const navspace::InputError&) {
    // The documented way to refuse an input.
  }
  return 0;
}
