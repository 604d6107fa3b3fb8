// The PCL refinement steps, kept in this one translation unit (PCL templates are slow to build).
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>
#include <pcl/surface/mls.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "core/format_internal.h"
#include "core/clock_internal.h"
#include "core/kdtree_internal.h"
#include "navspace/core/primitives.h"
#include "navspace/core/error.h"
#include "navspace/regulation/regulation.h"

#include <cstdio>
#include <string>

namespace navspace {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using internal::Clock;
using internal::Seconds;

pcl::PointNormal ToPcl(const Vec3& p, const Vec3& n) {
  pcl::PointNormal q;
  q.x = static_cast<float>(p.x());
  q.y = static_cast<float>(p.y());
  q.z = static_cast<float>(p.z());
  q.normal_x = static_cast<float>(n.x());
  q.normal_y = static_cast<float>(n.y());
  q.normal_z = static_cast<float>(n.z());
  q.curvature = 0.0f;
  return q;
}

Vec3 Position(const pcl::PointNormal& q) { return Vec3(q.x, q.y, q.z); }
Vec3 Normal(const pcl::PointNormal& q) { return Vec3(q.normal_x, q.normal_y, q.normal_z); }

// Median distance from a point to its 4th nearest neighbour (the auto leaf), over distinct
// positions: a kept point that lies on the faces of several regions is regulated once per region
// to the same place, and those copies say nothing about the surface's sampling.
double TypicalSpacing(const Points& points) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : points) box.extend(p);
  const double quantum = 1e-6 * std::max(box.sizes().maxCoeff(), 1e-300);
  std::vector<std::array<long long, 3>> keys;
  keys.reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 q = (p - box.min()) / quantum;
    keys.push_back({std::llround(q.x()), std::llround(q.y()), std::llround(q.z())});
  }
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return keys[a] < keys[b]; });
  Points distinct;
  for (size_t k = 0; k < order.size(); ++k) {
    if (k == 0 || keys[order[k]] != keys[order[k - 1]]) distinct.push_back(points[order[k]]);
  }
  if (distinct.size() < 5) return 0.0;
  const internal::KdTree tree(distinct);
  std::vector<double> d;
  const size_t stride = std::max<size_t>(1, distinct.size() / 2000);
  for (size_t i = 0; i < distinct.size(); i += stride) {
    std::vector<double> d2;
    tree.Nearest(distinct[i], 5, &d2);
    d.push_back(std::sqrt(d2.back()));
  }
  return Median(std::move(d));
}

void CheckLength(const char* field, const std::optional<double>& v) {
  if (v && !(*v > 0.0 && std::isfinite(*v))) {
    throw OptionError(field, std::to_string(*v), std::string(field) + " > 0 and finite, or auto");
  }
}

}  // namespace

void RefinementOptions::Validate() const {
  CheckLength("refinement.leaf_size", leaf_size);
  CheckLength("refinement.search_radius", search_radius);
  CheckLength("refinement.edge_spacing", edge_spacing);
  CheckLength("refinement.mls_radius", mls_radius);
  if (!(mu >= 1.0 && std::isfinite(mu))) {
    throw OptionError("refinement.mu", std::to_string(mu), "mu >= 1 and finite");
  }
  if (max_nearest_neighbors < 3 || max_nearest_neighbors > 10000) {
    throw OptionError("refinement.max_nearest_neighbors", std::to_string(max_nearest_neighbors),
                      "3 <= max_nearest_neighbors <= 10000");
  }
  if (polynomial_order < 0 || polynomial_order > 5) {
    throw OptionError("refinement.polynomial_order", std::to_string(polynomial_order),
                      "0 <= polynomial_order <= 5");
  }
  if (interpolate && !triangulate) {
    throw OptionError("refinement.interpolate", "on",
                      "interpolation needs the triangulation (turn both off, or triangulate on)");
  }
}

RefinedCloud RefinePoints(const RegulatedCloud& regulated, const RefinementOptions& options) {
  options.Validate();
  RefinedCloud out;
  if (regulated.points.empty()) return out;
  const double spacing = TypicalSpacing(regulated.points);
  out.leaf_size = options.leaf_size.value_or(spacing > 0.0 ? spacing : 1.0);
  out.search_radius = options.search_radius.value_or(3.0 * out.leaf_size);
  out.edge_spacing = options.edge_spacing.value_or(0.5 * out.leaf_size);
  out.mls_radius = options.mls_radius.value_or(2.0 * out.leaf_size);

  auto cloud = pcl::make_shared<Cloud>();
  cloud->reserve(regulated.points.size());
  for (size_t i = 0; i < regulated.points.size(); ++i) {
    cloud->push_back(ToPcl(regulated.points[i], regulated.normals[i]));
  }

  // 3. Voxel grid: one averaged point (and normal) per occupied leaf.
  auto t = Clock::now();
  if (options.voxel_grid) {
    // PCL's grid indexes its cells with 32-bit integers and switches itself off (keeping every
    // point) beyond; a leaf below float precision collapses all into one. Neither is allowed.
    Eigen::AlignedBox3d box;
    for (const Vec3& p : regulated.points) box.extend(p);
    auto fits = [&](double leaf) {
      double cells = 1.0;
      for (int a = 0; a < 3; ++a) cells *= std::floor(box.sizes()(a) / leaf) + 1.0;
      return cells < 2147483647.0 && static_cast<float>(leaf) > 0.0f;
    };
    if (!fits(out.leaf_size)) {
      double smallest = std::max(out.leaf_size, 1e-300);  // doubled until it fits: the advice
      while (!fits(smallest)) smallest *= 2.0;
      throw OptionError("refinement.leaf_size", internal::ShortNumber(out.leaf_size),
                        "at least about " + internal::ShortNumber(smallest) +
                            " for this cloud (PCL's voxel grid holds at most 2^31 cells)");
    }
    pcl::VoxelGrid<pcl::PointNormal> grid;
    grid.setInputCloud(cloud);
    const float leaf = static_cast<float>(out.leaf_size);
    grid.setLeafSize(leaf, leaf, leaf);
    auto down = pcl::make_shared<Cloud>();
    grid.filter(*down);
    for (auto& q : *down) {
      const Vec3 n = Normal(q);
      const Vec3 u = n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3::UnitZ();
      q.normal_x = static_cast<float>(u.x());
      q.normal_y = static_cast<float>(u.y());
      q.normal_z = static_cast<float>(u.z());
    }
    cloud = down;
  }
  out.after_voxel_grid = static_cast<int>(cloud->size());
  out.times.voxel_grid_s = Seconds(t);

  // 4. Greedy projection triangulation, with the hull faces' normals.
  t = Clock::now();
  std::vector<pcl::Vertices> polygons;
  if (options.triangulate && cloud->size() >= 3) {
    auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointNormal>>();
    tree->setInputCloud(cloud);
    pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
    gp3.setSearchRadius(out.search_radius);
    gp3.setMu(options.mu);
    gp3.setMaximumNearestNeighbors(options.max_nearest_neighbors);
    gp3.setMaximumSurfaceAngle(M_PI / 4);
    gp3.setMinimumAngle(M_PI / 18);
    gp3.setMaximumAngle(2 * M_PI / 3);
    gp3.setNormalConsistency(false);
    gp3.setInputCloud(cloud);
    gp3.setSearchMethod(tree);
    gp3.reconstruct(polygons);
    out.mesh_vertices.reserve(cloud->size());
    for (const auto& q : *cloud) out.mesh_vertices.push_back(Position(q));
    for (const auto& poly : polygons) {
      if (poly.vertices.size() != 3) continue;
      out.triangles.push_back({static_cast<int>(poly.vertices[0]),
                               static_cast<int>(poly.vertices[1]),
                               static_cast<int>(poly.vertices[2])});
    }
  }
  out.times.triangulate_s = Seconds(t);

  // 5. Interpolation: points along every mesh edge, at most edge_spacing apart.
  t = Clock::now();
  if (options.interpolate && !out.triangles.empty()) {
    std::set<std::pair<int, int>> edges;
    for (const auto& tri : out.triangles) {
      for (int k = 0; k < 3; ++k) {
        const int a = tri[k], b = tri[(k + 1) % 3];
        edges.emplace(std::min(a, b), std::max(a, b));
      }
    }
    const Cloud vertices = *cloud;
    // Bounded before anything is added: an edge spacing far below the edges' lengths would add
    // more points than memory holds.
    double added = 0.0;
    for (const auto& [a, b] : edges) {
      added +=
          std::floor((Position(vertices[b]) - Position(vertices[a])).norm() / out.edge_spacing);
    }
    if (added > kMaxRefinedPoints) {
      throw OptionError("refinement.edge_spacing", internal::ShortNumber(out.edge_spacing),
                        "at most " + internal::ShortNumber(kMaxRefinedPoints) +
                            " points on the mesh edges (this spacing adds " +
                            internal::ShortNumber(added) + ")");
    }
    for (const auto& [a, b] : edges) {
      const Vec3 pa = Position(vertices[a]), pb = Position(vertices[b]);
      const Vec3 na = Normal(vertices[a]), nb = Normal(vertices[b]);
      const int n = static_cast<int>(std::floor((pb - pa).norm() / out.edge_spacing));
      for (int k = 1; k <= n; ++k) {
        const double f = static_cast<double>(k) / (n + 1);
        const Vec3 nn = (1.0 - f) * na + f * nb;
        cloud->push_back(ToPcl(pa + f * (pb - pa), nn.norm() > 0.0 ? Vec3(nn.normalized()) : na));
      }
    }
  }
  out.after_interpolation = static_cast<int>(cloud->size());
  out.times.interpolate_s = Seconds(t);

  // 6. Moving least squares smoothing.
  t = Clock::now();
  if (options.smooth && cloud->size() >= 3) {
    auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointNormal>>();
    pcl::MovingLeastSquares<pcl::PointNormal, pcl::PointNormal> mls;
    // The smoothing's cost grows with the points in each query's radius: checked on a sample
    // first, so an absurd radius is an error, not minutes of work.
    tree->setInputCloud(cloud);
    std::vector<int> index;
    std::vector<float> sqr;
    double neighbours = 0.0;
    const std::size_t samples = std::min<std::size_t>(32, cloud->size());
    for (std::size_t k = 0; k < samples; ++k) {
      neighbours +=
          tree->radiusSearch((*cloud)[k * cloud->size() / samples], out.mls_radius, index, sqr);
    }
    neighbours /= static_cast<double>(samples);
    if (neighbours > kMaxMlsNeighbours) {
      throw OptionError("refinement.mls_radius", internal::ShortNumber(out.mls_radius),
                        "at most " + internal::ShortNumber(kMaxMlsNeighbours) +
                            " points within the radius (this one holds " +
                            internal::ShortNumber(neighbours) +
                            " on average; the default is 2 leaves, " +
                            internal::ShortNumber(2.0 * out.leaf_size) + ")");
    }
    mls.setInputCloud(cloud);
    mls.setSearchMethod(tree);
    mls.setSearchRadius(out.mls_radius);
    mls.setPolynomialOrder(options.polynomial_order);
    mls.setComputeNormals(false);
    Cloud smoothed;
    mls.process(smoothed);
    out.points.reserve(smoothed.size());
    for (const auto& q : smoothed) out.points.push_back(Position(q));
  } else {
    for (const auto& q : *cloud) out.points.push_back(Position(q));
  }
  out.times.smooth_s = Seconds(t);
  return out;
}

}  // namespace navspace
