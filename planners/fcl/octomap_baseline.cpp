#include "navspace/fcl/octomap_baseline.h"

#include <fcl/fcl.h>
#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <chrono>
#include <cmath>
#include <string>

#include "navspace/core/error.h"

namespace navspace::fcl {

struct OctoMapBaseline::Impl {
  std::shared_ptr<octomap::OcTree> tree;  // the occupied cells the robot is checked against
  std::shared_ptr<::fcl::CollisionGeometryd> geometry;
  std::unique_ptr<::fcl::CollisionObjectd> object;
};

namespace {

constexpr double kMaxBoundsCells = 5e7;

octomap::point3d At(const Vec3& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace

void OctoMapBaselineOptions::Validate() const {
  if (!(resolution > 0.0 && std::isfinite(resolution))) {
    throw OptionError("resolution", Num(resolution), "resolution > 0 and finite");
  }
  if (!(max_range >= 0.0 && std::isfinite(max_range))) {
    throw OptionError("max_range", Num(max_range), "max_range >= 0 and finite (0: no limit)");
  }
  if (unknown == Unknown::kOccupied) {
    if (bounds.isEmpty() || !bounds.min().allFinite() || !bounds.max().allFinite()) {
      throw OptionError("bounds", "empty", "a finite box where unseen cells are occupied");
    }
    const Eigen::Array3d cells = (bounds.sizes() / resolution).array().ceil() + 1.0;
    if (!(cells.prod() <= kMaxBoundsCells)) {
      throw OptionError("resolution", Num(resolution),
                        "at most 5e7 cells in the bounds (" + Num(cells.prod()) + " asked)");
    }
  }
}

OctoMapBaseline::OctoMapBaseline(const Points& points, const Trajectory& poses,
                                 const std::vector<Observation>& observations,
                                 const OctoMapBaselineOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  const auto t0 = std::chrono::steady_clock::now();
  options.Validate();
  if (points.empty()) throw InputError("the point cloud for the OctoMap baseline is empty");
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw InputError("point " + std::to_string(i) + " is not finite");
  }
  const bool occupied_unknown = options.unknown == OctoMapBaselineOptions::Unknown::kOccupied;
  auto hits = std::make_shared<octomap::OcTree>(options.resolution);
  if (!occupied_unknown) {
    for (const Vec3& p : points) hits->updateNode(At(p), true, /*lazy_eval=*/true);
    hits->updateInnerOccupancy();
    impl_->tree = hits;
  } else {
    if (poses.empty()) throw InputError("the OctoMap baseline's carving needs poses");
    if (observations.empty() && !(options.max_range > 0.0)) {
      throw OptionError("max_range", "0",
                        "a range > 0 where no observations say which pose saw which point");
    }
    // The points each pose saw: its observations, or everything within range.
    std::vector<octomap::Pointcloud> scans(poses.size());
    if (!observations.empty()) {
      for (const Observation& o : observations) {
        if (o.pose < 0 || o.pose >= static_cast<int>(poses.size()) || o.point < 0 ||
            o.point >= static_cast<int>(points.size())) {
          throw InputError("observation (pose " + std::to_string(o.pose) + ", point " +
                           std::to_string(o.point) + ") names a missing pose or point");
        }
        scans[o.pose].push_back(At(points[o.point]));
      }
    } else {
      const double r2 = options.max_range * options.max_range;
      for (size_t k = 0; k < poses.size(); ++k) {
        for (const Vec3& p : points) {
          if ((p - poses[k].position).squaredNorm() <= r2) scans[k].push_back(At(p));
        }
      }
    }
    const double range = options.max_range > 0.0 ? options.max_range : -1.0;
    for (size_t k = 0; k < poses.size(); ++k) {
      if (scans[k].size() == 0) continue;
      stats_.rays += scans[k].size();
      hits->insertPointCloud(scans[k], At(poses[k].position), range, /*lazy_eval=*/true);
    }
    hits->updateInnerOccupancy();
    // Unknown is occupied: every cell of the bounds that no ray made free goes into the tree
    // the robot is checked against, with the cells the points occupy.
    auto occupied = std::make_shared<octomap::OcTree>(options.resolution);
    const octomap::OcTreeKey lo = hits->coordToKey(At(options.bounds.min()));
    const octomap::OcTreeKey hi = hits->coordToKey(At(options.bounds.max()));
    octomap::OcTreeKey key;
    for (unsigned x = lo[0]; x <= hi[0]; ++x) {
      key[0] = static_cast<octomap::key_type>(x);
      for (unsigned y = lo[1]; y <= hi[1]; ++y) {
        key[1] = static_cast<octomap::key_type>(y);
        for (unsigned z = lo[2]; z <= hi[2]; ++z) {
          key[2] = static_cast<octomap::key_type>(z);
          const octomap::OcTreeNode* node = hits->search(key);
          if (node != nullptr && !hits->isNodeOccupied(node)) {
            ++stats_.free_cells;
          } else {
            occupied->updateNode(key, true, /*lazy_eval=*/true);
          }
        }
      }
    }
    occupied->updateInnerOccupancy();
    occupied->prune();
    impl_->tree = occupied;
  }
  for (auto it = impl_->tree->begin_leafs(), end = impl_->tree->end_leafs(); it != end; ++it) {
    if (impl_->tree->isNodeOccupied(*it)) ++stats_.occupied_cells;
  }
  impl_->geometry =
      std::make_shared<::fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(impl_->tree));
  impl_->object =
      std::make_unique<::fcl::CollisionObjectd>(impl_->geometry, ::fcl::Transform3d::Identity());
  impl_->object->computeAABB();
  stats_.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

OctoMapBaseline::~OctoMapBaseline() = default;

bool OctoMapBaseline::SphereFree(const Vec3& centre, double radius) const {
  ::fcl::Transform3d pose = ::fcl::Transform3d::Identity();
  pose.translation() = centre;
  const ::fcl::CollisionObjectd robot(std::make_shared<::fcl::Sphered>(std::max(radius, 1e-12)),
                                      pose);
  ::fcl::CollisionRequestd request;
  ::fcl::CollisionResultd result;
  ::fcl::collide(&robot, impl_->object.get(), request, result);
  return !result.isCollision();
}

void OctoMapBaseline::WriteBinary(const std::string& path) const {
  if (!impl_->tree->writeBinaryConst(path)) {
    throw OutputError(path, "cannot write the OctoMap");
  }
}

}  // namespace navspace::fcl
