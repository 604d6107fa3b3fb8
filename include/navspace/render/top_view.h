#pragma once
/// @file
/// Top-view pictures (SVG) like the paper's figures: map points, hull outlines, trajectory, seeds.
/// The view looks down the map's up direction (FreeSpaceMap::up, estimated by the build), onto
/// the plane across it drawn along AxesAcross(up): for a z-up map the x-y plane with x to the
/// right, for a y-down map (KITTI, ORB-SLAM) the x-z plane seen from above.

#include <array>
#include <string>
#include <vector>

#include "navspace/pipeline/free_space_map.h"

namespace navspace {

struct TopViewOptions {
  /// Picture width in pixels; the height follows the data's aspect ratio.
  int width_px = 1000;
  std::string title;
  /// Points outside this percentile box of the raw points are left out of the framing (they are
  /// far outliers that would shrink everything else to a dot). (50, 100].
  double frame_percentile = 99.0;
  /// Optional segments drawn in red (e.g. the true walls), in the map frame.
  Segments reference_segments;
  /// Optional planned paths (polylines), drawn in purple over everything, with the start as a
  /// ring and the goal as a filled dot.
  std::vector<Points> paths;
  /// Optional smooth trajectories (densely sampled), drawn in orange-red over the paths.
  std::vector<Points> trajectories;
};

/// @param raw_points points drawn in grey (e.g. all input points); may be empty.
std::string RenderTopViewSvg(const FreeSpaceMap& map, const Points& raw_points,
                             const TopViewOptions& options = {});

/// Where a top view puts a map point: coordinates along AxesAcross(up) and the height along up.
class TopViewProjection {
 public:
  /// @param up unit length (FreeSpaceMap::up).
  explicit TopViewProjection(const Vec3& up);
  Eigen::Vector2d operator()(const Vec3& p) const { return {e1_.dot(p), e2_.dot(p)}; }
  double Height(const Vec3& p) const { return up_.dot(p); }

 private:
  Vec3 up_, e1_, e2_;
};

/// Convex hull of 2-D points, counter-clockwise, no repeated end point.
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> points);

}  // namespace navspace
