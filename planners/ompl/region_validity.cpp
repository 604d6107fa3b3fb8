#include "navspace/ompl/region_validity.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <stdexcept>
#include <string>

#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"

namespace navspace::ompl {

namespace ob = ::ompl::base;

StateReader::StateReader(const ob::StateSpacePtr& space) {
  if (space->getType() == ob::STATE_SPACE_SE3) {
    se3_ = true;
  } else if (space->getType() == ob::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3) {
    se3_ = false;
  } else {
    throw InputError(
        "navspace regions check states of R^3 (RealVectorStateSpace(3)) "
        "or SE(3) only, not of space '" +
        space->getName() + "'");
  }
}

Vec3 StateReader::Position(const ob::State* state) const {
  if (se3_) {
    const auto* s = state->as<ob::SE3StateSpace::StateType>();
    return Vec3(s->getX(), s->getY(), s->getZ());
  }
  const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return Vec3(v[0], v[1], v[2]);
}

Eigen::Quaterniond StateReader::Orientation(const ob::State* state) const {
  if (!se3_) return Eigen::Quaterniond::Identity();
  const auto& r = state->as<ob::SE3StateSpace::StateType>()->rotation();
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized();
}

namespace {
// Robots whose extent depends on the orientation.
bool Oriented(const RobotShape& s) {
  return s.kind == RobotShape::Kind::kBox || s.kind == RobotShape::Kind::kCapsule;
}
}  // namespace

RegionQueries::RegionQueries(const FreeSpaceMap& map, const RobotShape& shape) : shape_(shape) {
  shape.Validate();
  RegionIndexOptions o;
  o.robot_radius = shape.kind == RobotShape::Kind::kSphere ? shape.radius : 0.0;
  index_ = std::make_shared<RegionIndex>(map.regions, o);
  if (Oriented(shape)) {
    RegionIndexOptions m;
    m.robot_radius = shape.BoundingRadius();
    motion_index_ = std::make_shared<RegionIndex>(map.regions, m);
  } else {
    motion_index_ = index_;
  }
}

namespace {
// The rotated robot's support along each face normal a (how far it reaches beyond its position
// along a): a box, sum_k e_k |a . R u_k|; a capsule, r + l |a . R z|. Taking it off b is the
// exact erosion of the face by the robot in that orientation.
Eigen::VectorXd Support(const Polytope& P, const Mat3& R, const RobotShape& shape) {
  if (shape.kind == RobotShape::Kind::kBox) return (P.A() * R).cwiseAbs() * shape.half_extents;
  return (shape.half_length * (P.A() * R.col(2)).cwiseAbs()).array() + shape.radius;
}
}  // namespace

bool RegionQueries::Valid(const Vec3& x, const Eigen::Quaterniond& q) const {
  if (!Oriented(shape_)) return index_->Contains(x);
  if (!x.allFinite()) return false;
  const Mat3 R = q.toRotationMatrix();
  for (int i : index_->Candidates(x)) {
    const Polytope& P = index_->eroded(i);
    if (((P.A() * x - P.b() + Support(P, R, shape_)).array() <= 0.0).all()) return true;
  }
  return false;
}

double RegionQueries::MotionReach(const Vec3& p1, const Eigen::Quaterniond& q1, const Vec3& p2,
                                  const Eigen::Quaterniond& q2) const {
  if (!Oriented(shape_)) {
    const SegmentCover c = index_->Cover(p1, p2);
    return c.start_inside ? c.t : 0.0;
  }
  // The bounding ball's cover holds the shape in every orientation.
  const SegmentCover ball = motion_index_->Cover(p1, p2);
  if (ball.whole()) return 1.0;
  if (!p1.allFinite() || !p2.allFinite()) return 0.0;
  const double theta = q1.angularDistance(q2);  // the shorter arc, as OMPL's SO(3) interpolates
  const double reach_radius = shape_.BoundingRadius();
  // Piece [ta, tb]: every state of it holds the shape at the middle orientation grown by the
  // rotation's displacement (at most theta (tb - ta) / 2 x the bounding radius) placed on the
  // piece's position segment; one region holding that at both ends holds it along the piece.
  auto fits = [&](double ta, double tb) {
    const Vec3 a = p1 + ta * (p2 - p1), b = p1 + tb * (p2 - p1);
    const Mat3 R = q1.slerp(0.5 * (ta + tb), q2).toRotationMatrix();
    const double grow = 0.5 * theta * (tb - ta) * reach_radius;
    for (int i : index_->Candidates(a)) {
      const Polytope& P = index_->eroded(i);
      const Eigen::VectorXd s = Support(P, R, shape_).array() + grow;
      if (((P.A() * a - P.b() + s).array() <= 0.0).all() &&
          ((P.A() * b - P.b() + s).array() <= 0.0).all()) {
        return true;
      }
    }
    return false;
  };
  constexpr int kMaxDepth = 10;  // pieces down to 1/1024 of the motion
  struct Piece {
    double ta, tb;
    int depth;
  };
  std::vector<Piece> stack = {{0.0, 1.0, 0}};
  double reached = 0.0;
  while (!stack.empty()) {  // the pieces in order along the motion, left halves first
    const Piece p = stack.back();
    stack.pop_back();
    if (fits(p.ta, p.tb)) {
      reached = p.tb;
      continue;
    }
    if (p.depth >= kMaxDepth) return reached;
    const double tm = 0.5 * (p.ta + p.tb);
    stack.push_back({tm, p.tb, p.depth + 1});
    stack.push_back({p.ta, tm, p.depth + 1});
  }
  return 1.0;
}

std::optional<Vec3> RegionQueries::Anchor(const Vec3& x, const Eigen::Quaterniond& q) const {
  if (!Oriented(shape_) || !x.allFinite() || motion_index_->Contains(x)) return std::nullopt;
  const Mat3 R = q.toRotationMatrix();
  // An anchor in region j's ball erosion E_j, reached from x at orientation q inside region i
  // eroded by the shape at q (a polytope: the support is fixed for fixed q), which holds both
  // ends and so (convexity) the segment. Region i's own E_i lies inside it; a thin region whose
  // E_i is empty passes to an overlapping region j that the ball fits.
  auto anchor_in = [&](const Polytope& shaped, int j) -> std::optional<Vec3> {
    const Polytope& E = motion_index_->eroded(j);
    if (E.num_faces() == 0) return std::nullopt;
    // The radius is the one the centre achieves in both: positive, it lies strictly inside both.
    const ChebyshevBall ball = ComputeIntersectionBall(shaped, E, x);
    if (ball.ok && ball.radius > 0.0) return ball.center;
    return std::nullopt;
  };
  for (int i : index_->Candidates(x)) {
    const Polytope& P = index_->eroded(i);
    const Eigen::VectorXd support = Support(P, R, shape_);
    if (!((P.A() * x - P.b() + support).array() <= 0.0).all()) continue;
    const Polytope shaped(P.A(), P.b() - support);
    if (auto a = anchor_in(shaped, i)) return a;
    for (int j = 0; j < motion_index_->size(); ++j) {
      if (j == i) continue;
      if (auto a = anchor_in(shaped, j)) return a;
    }
  }
  return std::nullopt;
}

double RegionQueries::Clearance(const Vec3& x, const Eigen::Quaterniond& q) const {
  if (!Oriented(shape_)) return index_->Clearance(x);
  const Mat3 R = q.toRotationMatrix();
  double best = -std::numeric_limits<double>::infinity();
  for (int i : index_->Candidates(x)) {
    const Polytope& P = index_->eroded(i);
    best = std::max(best, -(P.A() * x - P.b() + Support(P, R, shape_)).maxCoeff());
  }
  if (best >= 0.0) return best;
  // Outside every box-eroded region: the regions' own lower bound, or 0 where x lies inside a
  // region but the box does not fit (no better bound is known).
  return std::min(0.0, index_->Clearance(x));
}

RegionValidityChecker::RegionValidityChecker(const ob::SpaceInformationPtr& si,
                                             std::shared_ptr<const RegionQueries> queries)
    : ob::StateValidityChecker(si), queries_(std::move(queries)), reader_(si->getStateSpace()) {
  if (queries_ == nullptr) throw InputError("RegionValidityChecker: the region queries are null");
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::BOUNDED_APPROXIMATE;
}

bool RegionValidityChecker::isValid(const ob::State* state) const {
  return si_->satisfiesBounds(state) &&
         queries_->Valid(reader_.Position(state), reader_.Orientation(state));
}

double RegionValidityChecker::clearance(const ob::State* state) const {
  return queries_->Clearance(reader_.Position(state), reader_.Orientation(state));
}

RegionMotionValidator::RegionMotionValidator(const ob::SpaceInformationPtr& si,
                                             std::shared_ptr<const RegionQueries> queries)
    : ob::MotionValidator(si), queries_(std::move(queries)), reader_(si->getStateSpace()) {
  if (queries_ == nullptr) throw InputError("RegionMotionValidator: the region queries are null");
}

bool RegionMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  // The end state first, as OMPL's discrete validator does.
  const bool ok = si_->satisfiesBounds(s2) &&
                  queries_->MotionReach(reader_.Position(s1), reader_.Orientation(s1),
                                        reader_.Position(s2), reader_.Orientation(s2)) >= 1.0;
  if (ok) {
    ++valid_;
  } else {
    ++invalid_;
  }
  return ok;
}

bool RegionMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                        std::pair<ob::State*, double>& lastValid) const {
  double t = queries_->MotionReach(reader_.Position(s1), reader_.Orientation(s1),
                                   reader_.Position(s2), reader_.Orientation(s2));
  if (t >= 1.0 && si_->satisfiesBounds(s2)) {
    ++valid_;
    return true;
  }
  ++invalid_;
  // The bounds are a box: the straight motion of the position leaves it at most once.
  if (!si_->satisfiesBounds(s2)) {
    const ob::RealVectorBounds& b =
        reader_.is_se3() ? si_->getStateSpace()->as<ob::SE3StateSpace>()->getBounds()
                         : si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
    const Polytope box =
        Polytope::Box(Vec3(b.low[0], b.low[1], b.low[2]), Vec3(b.high[0], b.high[1], b.high[2]));
    double t0 = 0.0, t1 = 0.0;
    if (!box.ClipSegment(reader_.Position(s1), reader_.Position(s2), &t0, &t1) || t0 > 0.0)
      t1 = 0.0;
    t = std::min(t, t1);
  }
  lastValid.second = std::min(t, 1.0);
  if (lastValid.first != nullptr) {
    si_->getStateSpace()->interpolate(s1, s2, lastValid.second, lastValid.first);
  }
  return false;
}

void SetBoundsFromRegions(const RegionIndex& index, double pad, ob::StateSpace* space) {
  ob::RealVectorBounds bounds(3);
  Eigen::AlignedBox3d box = index.bounds();
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Vec3::Zero(), Vec3::Ones());
  for (int k = 0; k < 3; ++k) {
    bounds.setLow(k, box.min()[k] - pad);
    bounds.setHigh(k, box.max()[k] + pad);
  }
  if (space->getType() == ob::STATE_SPACE_SE3) {
    space->as<ob::SE3StateSpace>()->setBounds(bounds);
  } else {
    space->as<ob::RealVectorStateSpace>()->setBounds(bounds);
  }
}

}  // namespace navspace::ompl
