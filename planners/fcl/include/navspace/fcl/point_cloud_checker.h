#pragma once
/// @file
/// The independent safety check: a robot shape at a pose, or a sphere swept along a path,
/// tested against raw map points through FCL. The regions' answers are compared with it.
///
/// Two representations of the points: kBoxes, a bounding-volume hierarchy (OBBRSS) of a cube of
/// side `resolution` per point, or by default the points as they are (a triangle of 1e-6 of
/// the cloud's extent through each, twelve times cheaper to build than cubes); kOcTree, an OctoMap
/// occupancy tree at `resolution` (leaf size) through FCL's OcTree support, what an OctoMap-based
/// planner sees. Queries are const and thread safe.

#include <Eigen/Geometry>

#include <memory>
#include <optional>

#include "navspace/core/types.h"
#include "navspace/planning/robot_shape.h"

namespace navspace::fcl {

struct PointCloudCheckerOptions {
  enum class Representation { kBoxes, kOcTree };
  Representation representation = Representation::kBoxes;
  /// kBoxes: cube side; kOcTree: leaf size (map units). nullopt: for kBoxes the points as they
  /// are (resolution() then gives 1e-6 of the cloud's extent, the triangles' size: a point is
  /// blurred by at most half of it), 0.05 for kOcTree.
  std::optional<double> resolution;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

class PointCloudChecker {
 public:
  /// @throws InputError on an empty or non-finite cloud; OptionError on invalid options.
  explicit PointCloudChecker(const Points& points, const PointCloudCheckerOptions& options = {});
  ~PointCloudChecker();
  PointCloudChecker(const PointCloudChecker&) = delete;
  PointCloudChecker& operator=(const PointCloudChecker&) = delete;

  double resolution() const { return resolution_; }

  /// True iff the robot at `position` with orientation `q` touches no point (no point's
  /// triangle or cube, no occupied leaf). A point robot is tested as a sphere of radius 1e-9 of the
  /// extent.
  bool Free(const RobotShape& shape, const Vec3& position,
            const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) const;
  bool SphereFree(const Vec3& centre, double radius) const {
    return Free(RobotShape::Sphere(radius), centre);
  }
  /// A sphere translated along each straight piece sweeps a capsule: checked exactly as one.
  bool PathFree(const Points& waypoints, double radius) const;
  /// Distance from the polyline (or a single point) to the cloud.
  double PathClearance(const Points& waypoints) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double resolution_ = 0.0;
  double tiny_ = 0.0;
};

}  // namespace navspace::fcl
