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
#include <optional>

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
  /// The largest t in [0, 1] such that the motion from (p1, q1) to (p2, q2) (position linear,
  /// orientation along the shorter great arc, as OMPL's SE(3) interpolates) is valid on [0, t]:
  /// 1 for a valid motion. Points and spheres: exact (the segment cover). Boxes and capsules:
  /// certified, and exact at the ends: where the bounding ball's cover does not accept the whole
  /// motion, pieces of it are accepted when the shape at the piece's middle orientation, grown
  /// by the most any of its points moves by the rotation over the piece (angle x bounding
  /// radius), fits in one region at both ends of the piece (convexity then holds it along the
  /// piece); a piece that does not is halved, down to 1/1024 of the motion. A motion of zero
  /// length is accepted exactly when Valid() accepts its state, so states and motions agree.
  double MotionReach(const Vec3& p1, const Eigen::Quaterniond& q1, const Vec3& p2,
                     const Eigen::Quaterniond& q2) const;
  /// Boxes and capsules at x with orientation q where the shape fits (Valid) but its bounding ball
  /// does not (beside a wall): a point where the ball fits, inside a region that holds the shape
  /// at x eroded by the shape at q, so the motion from x to it at orientation q stays valid
  /// (convexity) and from it on any orientation is. That region's own ball erosion is tried
  /// first (its Chebyshev centre); a region too thin for the ball passes to an overlapping one
  /// (the Chebyshev centre of the intersection). nullopt where the ball fits at x already, or no
  /// region allows it (or for points and spheres).
  std::optional<Vec3> Anchor(const Vec3& x, const Eigen::Quaterniond& q) const;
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

/// Motion checking with no resolution (RegionQueries::MotionReach): for points and spheres the
/// straight motion of the position is valid iff the regions' clip intervals cover [0, 1] (each
/// region is convex, so each interval is exact); for boxes and capsules every accepted motion is
/// valid in every state along it (certified pieces), and a state that isValid() accepts can be
/// reached (the pieces end in the exact per-state test), so planners do not stop short of a
/// valid goal beside a wall.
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
};

/// Bounds of the space from the regions' union (grown by `pad` map units on each side).
void SetBoundsFromRegions(const RegionIndex& index, double pad, ::ompl::base::StateSpace* space);

}  // namespace navspace::ompl
