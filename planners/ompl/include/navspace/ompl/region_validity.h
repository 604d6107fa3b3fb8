#pragma once
/// @file
/// OMPL validity checking on navspace regions: a state is valid iff the robot placed there lies
/// inside the union of the regions (so, by the regions' certificate, clear of every kept map
/// point by the map's margin).
///
/// State spaces: RealVectorStateSpace of dimension 3 (position) and SE3StateSpace (position and
/// orientation). Robots: a point, a sphere (the regions are eroded by its radius, exactly), or an
/// oriented box or capsule (exact per state: the support of the rotated shape is taken off each
/// face).
/// Queries are const and thread safe, as OMPL requires (the motion validator's valid/invalid
/// counts are OMPL's own plain counters, racy under concurrent calls as in OMPL's validators).

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

#include <Eigen/Geometry>

#include <memory>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/planning/region_index.h"
#include "navspace/planning/robot_shape.h"

namespace navspace::ompl {

/// Position (and orientation, identity for R^3) of an OMPL state of the supported spaces.
/// @throws InputError (a std::invalid_argument) for other state spaces.
class StateReader {
 public:
  explicit StateReader(const ::ompl::base::StateSpacePtr& space);
  Vec3 Position(const ::ompl::base::State* state) const;
  Eigen::Quaterniond Orientation(const ::ompl::base::State* state) const;
  bool is_se3() const { return se3_; }

 private:
  bool se3_ = false;
};

/// The index and shape both checkers share: built once per map and shape.
class RegionQueries {
 public:
  RegionQueries(const FreeSpaceMap& map, const RobotShape& shape);
  const RobotShape& shape() const { return shape_; }
  /// Eroded by the sphere's radius (0 for points, boxes and capsules): exact for points and
  /// spheres.
  const RegionIndex& index() const { return *index_; }
  std::shared_ptr<const RegionIndex> shared_index() const { return index_; }
  /// Eroded by the shape's bounding radius: what the motion validator uses for boxes and
  /// capsules.
  const RegionIndex& motion_index() const { return *motion_index_; }

  /// Exact validity of the robot at position x with orientation q.
  bool Valid(const Vec3& x, const Eigen::Quaterniond& q) const;
  /// Certified lower bound on the clearance (see RegionIndex::Clearance); for boxes and capsules,
  /// the depth of the shape-eroded region holding x, or minus a lower bound on the distance to
  /// the union.
  double Clearance(const Vec3& x, const Eigen::Quaterniond& q) const;

 private:
  RobotShape shape_;
  std::shared_ptr<const RegionIndex> index_;
  std::shared_ptr<const RegionIndex> motion_index_;
};

/// isValid(): the state satisfies the space's bounds and the robot lies in the union.
/// clearance(): a certified lower bound (clearanceComputationType = BOUNDED_APPROXIMATE).
class RegionValidityChecker : public ::ompl::base::StateValidityChecker {
 public:
  RegionValidityChecker(const ::ompl::base::SpaceInformationPtr& si,
                        std::shared_ptr<const RegionQueries> queries);
  bool isValid(const ::ompl::base::State* state) const override;
  double clearance(const ::ompl::base::State* state) const override;
  const RegionQueries& queries() const { return *queries_; }

 private:
  std::shared_ptr<const RegionQueries> queries_;
  StateReader reader_;
};

/// Exact motion checking, with no resolution: the straight motion of the position is valid iff
/// the regions' clip intervals cover [0, 1] (each region is convex, so each interval is exact).
/// Points and spheres: exact. Boxes and capsules: the regions are eroded by the shape's bounding
/// radius, so an accepted motion is valid in every orientation along it (conservative, never
/// unsafe).
/// The end state must also satisfy the space's bounds.
class RegionMotionValidator : public ::ompl::base::MotionValidator {
 public:
  RegionMotionValidator(const ::ompl::base::SpaceInformationPtr& si,
                        std::shared_ptr<const RegionQueries> queries);
  bool checkMotion(const ::ompl::base::State* s1, const ::ompl::base::State* s2) const override;
  /// On failure, lastValid.second is the largest fraction t with the motion valid on [0, t],
  /// and lastValid.first (if not null) is set to the state there.
  bool checkMotion(const ::ompl::base::State* s1, const ::ompl::base::State* s2,
                   std::pair<::ompl::base::State*, double>& lastValid) const override;

 private:
  std::shared_ptr<const RegionQueries> queries_;
  StateReader reader_;
  const RegionIndex& Index() const;
};

/// Bounds of the space from the regions' union (grown by `pad` map units on each side).
void SetBoundsFromRegions(const RegionIndex& index, double pad, ::ompl::base::StateSpace* space);

}  // namespace navspace::ompl
