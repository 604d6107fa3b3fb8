#include "navspace/fcl/point_cloud_checker.h"

#include <fcl/fcl.h>
#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "navspace/core/error.h"

namespace navspace::fcl {

struct PointCloudChecker::Impl {
  std::shared_ptr<::fcl::CollisionGeometryd> geometry;
  std::unique_ptr<::fcl::CollisionObjectd> cloud;
};

void PointCloudCheckerOptions::Validate() const {
  if (resolution && !(*resolution > 0.0 && std::isfinite(*resolution))) {
    throw OptionError("resolution", std::to_string(*resolution),
                      "resolution > 0 and finite, or auto");
  }
}

namespace {

// Twelve triangles of the cube of half side h about p.
void AddCube(const Vec3& p, double h, ::fcl::BVHModel<::fcl::OBBRSSd>* model) {
  Vec3 c[8];
  for (int k = 0; k < 8; ++k) c[k] = p + h * Vec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
  static const int faces[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5},
                                   {0, 4, 5}, {0, 5, 1}, {2, 3, 7}, {2, 7, 6},
                                   {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  for (const auto& f : faces) model->addTriangle(c[f[0]], c[f[1]], c[f[2]]);
}

// An equilateral triangle centred on p, of circumradius h, in the plane through p normal to
// (1, 2, 3): every point of it within h of p, so a shape that reaches p touches it and one that
// touches it comes within h of p. Tilted against the axes, so that a shape that just touches p
// (an axis-aligned face, say) crosses it rather than lying in its plane.
void AddPointTriangle(const Vec3& p, double h, ::fcl::BVHModel<::fcl::OBBRSSd>* model) {
  const Vec3 n = Vec3(1.0, 2.0, 3.0).normalized();
  const Vec3 u = n.cross(Vec3::UnitX()).normalized(), v = n.cross(u);
  const double c = 0.5 * std::sqrt(3.0);
  model->addTriangle(p + h * u, p + h * (-0.5 * u + c * v), p + h * (-0.5 * u - c * v));
}

::fcl::Transform3d Pose(const Vec3& t, const Eigen::Quaterniond& q) {
  ::fcl::Transform3d T = ::fcl::Transform3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

}  // namespace

PointCloudChecker::PointCloudChecker(const Points& points, const PointCloudCheckerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  if (points.empty()) throw InputError("the point cloud for the FCL checker is empty");
  Eigen::AlignedBox3d box;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw InputError("point " + std::to_string(i) + " is not finite");
    box.extend(points[i]);
  }
  const double extent = std::max(box.diagonal().norm(), 1e-9);
  tiny_ = 1e-9 * extent;
  if (options.representation == PointCloudCheckerOptions::Representation::kBoxes) {
    resolution_ = options.resolution.value_or(1e-6 * extent);
    // The points as they are (no resolution given): a triangle through each, as good as a cube
    // of that size and a twelfth of the triangles. The cubes took 250 of the 370 ms of
    // `navspace plan` on the built-in world (two clouds of 4,500 points, the hierarchy built
    // over every triangle).
    const int n = static_cast<int>(points.size());
    auto model = std::make_shared<::fcl::BVHModel<::fcl::OBBRSSd>>();
    if (!options.resolution) {
      model->beginModel(n, 3 * n);
      for (const Vec3& p : points) AddPointTriangle(p, 0.5 * resolution_, model.get());
    } else {
      model->beginModel(12 * n, 8 * n);
      for (const Vec3& p : points) AddCube(p, 0.5 * resolution_, model.get());
    }
    model->endModel();
    impl_->geometry = model;
  } else {
    resolution_ = options.resolution.value_or(0.05);
    auto tree = std::make_shared<octomap::OcTree>(resolution_);
    for (const Vec3& p : points) tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true);
    tree->updateInnerOccupancy();
    impl_->geometry =
        std::make_shared<::fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(tree));
  }
  impl_->cloud =
      std::make_unique<::fcl::CollisionObjectd>(impl_->geometry, ::fcl::Transform3d::Identity());
  impl_->cloud->computeAABB();
}

PointCloudChecker::~PointCloudChecker() = default;

bool PointCloudChecker::Free(const RobotShape& shape, const Vec3& position,
                             const Eigen::Quaterniond& q) const {
  shape.Validate();
  std::shared_ptr<::fcl::CollisionGeometryd> g;
  switch (shape.kind) {
    case RobotShape::Kind::kPoint:
      g = std::make_shared<::fcl::Sphered>(tiny_);
      break;
    case RobotShape::Kind::kSphere:
      g = std::make_shared<::fcl::Sphered>(std::max(shape.radius, tiny_));
      break;
    case RobotShape::Kind::kBox:
      g = std::make_shared<::fcl::Boxd>((2.0 * shape.half_extents).cwiseMax(tiny_));
      break;
    case RobotShape::Kind::kCapsule:
      g = std::make_shared<::fcl::Capsuled>(std::max(shape.radius, tiny_), 2.0 * shape.half_length);
      break;
  }
  const ::fcl::CollisionObjectd robot(g, Pose(position, q));
  ::fcl::CollisionRequestd request;
  ::fcl::CollisionResultd result;
  ::fcl::collide(&robot, impl_->cloud.get(), request, result);
  return !result.isCollision();
}

namespace {
// The capsule swept by a sphere of radius r moving from p to q (a sphere where p == q).
::fcl::CollisionObjectd Swept(const Vec3& p, const Vec3& q, double r) {
  const Vec3 d = q - p;
  const double length = d.norm();
  if (!(length > 0.0))
    return ::fcl::CollisionObjectd(std::make_shared<::fcl::Sphered>(r),
                                   Pose(p, Eigen::Quaterniond::Identity()));
  const Eigen::Quaterniond rot = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / length);
  return ::fcl::CollisionObjectd(std::make_shared<::fcl::Capsuled>(r, length),
                                 Pose(0.5 * (p + q), rot));
}
}  // namespace

namespace {
// Calls visit(p, q) for each straight piece of the polyline (a single point: once, p == q).
template <class F>
void ForEachPiece(const Points& waypoints, F&& visit) {
  const size_t pieces = std::max<size_t>(1, waypoints.size() - 1);
  for (size_t k = 0; k < pieces; ++k) {
    visit(waypoints[k], waypoints[std::min(k + 1, waypoints.size() - 1)]);
  }
}
}  // namespace

bool PointCloudChecker::PathFree(const Points& waypoints, double radius) const {
  if (!(radius >= 0.0) || !std::isfinite(radius)) {
    throw OptionError("radius", std::to_string(radius), "radius >= 0 and finite");
  }
  if (waypoints.empty()) return true;
  const double r = std::max(radius, tiny_);
  bool free = true;
  ForEachPiece(waypoints, [&](const Vec3& p, const Vec3& q) {
    if (!free) return;
    const ::fcl::CollisionObjectd swept = Swept(p, q, r);
    ::fcl::CollisionRequestd request;
    ::fcl::CollisionResultd result;
    ::fcl::collide(&swept, impl_->cloud.get(), request, result);
    free = !result.isCollision();
  });
  return free;
}

double PointCloudChecker::PathClearance(const Points& waypoints) const {
  double best = std::numeric_limits<double>::infinity();
  if (waypoints.empty()) return best;
  ForEachPiece(waypoints, [&](const Vec3& p, const Vec3& q) {
    const ::fcl::CollisionObjectd swept = Swept(p, q, tiny_);
    ::fcl::DistanceRequestd request;
    ::fcl::DistanceResultd result;
    ::fcl::distance(&swept, impl_->cloud.get(), request, result);
    // The swept object has radius tiny_; a touching distance comes back as 0 or negative.
    best = std::min(best, std::max(0.0, result.min_distance + tiny_));
  });
  return best;
}

}  // namespace navspace::fcl
