#include "navspace/core/primitives.h"
#include "navspace/evaluation/metrics.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "navspace/core/error.h"
#include "core/random_internal.h"

namespace navspace {
namespace {

// A vertex within this of a wall's plane counts as on it (either side).
constexpr double kOnWallTolerance = 1e-9;

std::string FormatValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

double SegmentDistance(const Vec2& q, const Vec2& a, const Vec2& b) {
  return DistanceToSegment(q, a, b);
}

/// Vertices of a bounded polytope by brute force over face triples (for regions built by hand
/// without `vertices`). Tens of faces: at most a few thousand 3x3 solves.
Points EnumerateVertices(const Polytope& poly) {
  Points out;
  const int m = poly.num_faces();
  const double tol = 1e-9;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      for (int k = j + 1; k < m; ++k) {
        Mat3 M;
        M.row(0) = poly.A().row(i);
        M.row(1) = poly.A().row(j);
        M.row(2) = poly.A().row(k);
        if (std::abs(M.determinant()) < 1e-12) continue;
        const Vec3 x = M.partialPivLu().solve(Vec3(poly.b()(i), poly.b()(j), poly.b()(k)));
        if (!x.allFinite() || !poly.Contains(x, tol)) continue;
        bool duplicate = false;
        for (const Vec3& v : out) duplicate = duplicate || (v - x).norm() < 1e-9;
        if (!duplicate) out.push_back(x);
      }
    }
  }
  return out;
}

/// The vertices the metrics use for a region: its own, or computed from the polytope.
Points RegionVertices(const Region& r) {
  return r.vertices.empty() ? EnumerateVertices(r.polytope) : r.vertices;
}

/// The map's regions in the truth's world frame: x_world = map_from_world^-1 x_map. The map
/// itself where the two frames agree (the built-in worlds as built); else a copy in *storage.
const FreeSpaceMap& InTruthFrame(const FreeSpaceMap& map, const GroundTruth& truth,
                                 FreeSpaceMap* storage) {
  const Eigen::Isometry3d& T = truth.map_from_world;
  if (T.isApprox(Eigen::Isometry3d::Identity(), 0.0)) return map;
  const Mat3 R = T.linear();
  const Vec3 t = T.translation();
  auto to_world = [&](const Vec3& x) { return Vec3(R.transpose() * (x - t)); };
  storage->regions.clear();
  for (const Region& r : map.regions) {
    Region w = r;
    // A x_map <= b with x_map = R x_world + t: (A R) x_world <= b - A t.
    const Polytope::MatrixX3 A = r.polytope.A() * R;
    const Eigen::VectorXd b = r.polytope.b() - r.polytope.A() * t;
    w.polytope = Polytope(A, b);
    w.seed = to_world(r.seed);
    for (Vec3& v : w.vertices) v = to_world(v);
    w.ellipsoid.C = R.transpose() * r.ellipsoid.C * R;
    w.ellipsoid.d = to_world(r.ellipsoid.d);
    storage->regions.push_back(std::move(w));
  }
  storage->up = R.transpose() * map.up;
  return *storage;
}

struct RegionBox {
  const Polytope* polytope;
  Eigen::AlignedBox3d box;
  double volume;
};

/// Regions with a non-empty vertex set, with their boxes; counts the others in *skipped.
std::vector<RegionBox> RegionBoxes(const FreeSpaceMap& map, int* skipped) {
  std::vector<RegionBox> out;
  *skipped = 0;
  for (const Region& r : map.regions) {
    const Points v = RegionVertices(r);
    if (v.empty()) {
      ++*skipped;
      continue;
    }
    Eigen::AlignedBox3d box;
    for (const Vec3& p : v) box.extend(p);
    out.push_back(RegionBox{&r.polytope, box, box.volume()});
  }
  return out;
}

int CountContaining(const std::vector<RegionBox>& regions, const Vec3& x, bool stop_at_first) {
  int c = 0;
  for (const RegionBox& r : regions) {
    if (r.box.contains(x) && r.polytope->Contains(x, 0.0)) {
      ++c;
      if (stop_at_first) return c;
    }
  }
  return c;
}

Vec3 UniformInBox(internal::Rng& rng, const Eigen::AlignedBox3d& box) {
  // One draw after the other (z, y, x, the order GCC evaluated the arguments in): arguments of
  // one call are evaluated in an unspecified order, which made the samples compiler-dependent.
  const double z = rng.Uniform(box.min().z(), box.max().z());
  const double y = rng.Uniform(box.min().y(), box.max().y());
  const double x = rng.Uniform(box.min().x(), box.max().x());
  return Vec3(x, y, z);
}

}  // namespace

void EvaluationOptions::Validate() const {
  if (!(cell_length > 0.0) || !std::isfinite(cell_length)) {
    throw OptionError("EvaluationOptions.cell_length", FormatValue(cell_length), "cell_length > 0");
  }
  // Each sample is a region look-up (microseconds): 1e7 take seconds, 2e9 took minutes.
  if (samples < 1000 || samples > 10000000) {
    throw OptionError("EvaluationOptions.samples", std::to_string(samples),
                      "1000 <= samples <= 1e7");
  }
  if (!(deep_unsafe_depth >= 0.0) || !std::isfinite(deep_unsafe_depth)) {
    throw OptionError("EvaluationOptions.deep_unsafe_depth", FormatValue(deep_unsafe_depth),
                      "deep_unsafe_depth >= 0");
  }
}

std::vector<AreaError> ComputeBoundaryErrors(const FreeSpaceMap& given, const GroundTruth& truth,
                                             const EvaluationOptions& options) {
  options.Validate();
  FreeSpaceMap turned;
  const FreeSpaceMap& map = InTruthFrame(given, truth, &turned);
  const int n_walls = static_cast<int>(truth.walls.size());
  std::vector<AreaError> areas(n_walls);
  std::vector<std::vector<double>> best(n_walls);  // per wall, per cell: smallest offset s
  std::vector<std::vector<Vec2>> best_point(n_walls);
  std::vector<double> cell_len(n_walls);
  {
    // Cells along every wall: at most kMaxCells, whatever cell_length asks for (the evaluation
    // holds about 2 KB per cell: 1e7 cells took 12 GB, 2e5 take about 400 MB).
    constexpr double kMaxCells = 2e5;
    double total = 0.0;
    for (const WallSegment& wall : truth.walls) total += wall.Length() / options.cell_length;
    if (!(total <= kMaxCells)) {
      throw OptionError(
          "EvaluationOptions.cell_length", FormatValue(options.cell_length),
          "at most 2e5 cells along the walls (" + FormatValue(total) +
              " asked): cell_length >= " + FormatValue(options.cell_length * total / kMaxCells));
    }
  }
  for (int w = 0; w < n_walls; ++w) {
    const WallSegment& wall = truth.walls[w];
    const int cells =
        std::max(1, static_cast<int>(std::lround(wall.Length() / options.cell_length)));
    areas[w].area = wall.area;
    areas[w].outer = wall.outer;
    areas[w].wall = w;
    areas[w].cells = cells;
    cell_len[w] = wall.Length() / cells;
    best[w].assign(cells, std::numeric_limits<double>::infinity());
    best_point[w].assign(cells, Vec2::Zero());
  }
  auto offer = [&](int w, const Vec2& v, double t, double s) {
    const WallSegment& wall = truth.walls[w];
    if (t < 0.0 || t > wall.Length()) return;
    const int cell = std::min(areas[w].cells - 1, static_cast<int>(t / cell_len[w]));
    if (s < best[w][cell]) {
      best[w][cell] = s;
      best_point[w][cell] = v;
    }
  };
  for (const Region& r : map.regions) {
    for (const Vec3& p : RegionVertices(r)) {
      const Vec2 v = p.head<2>();
      if (truth.IsFree2D(v)) {
        for (int w = 0; w < n_walls; ++w) {
          const WallSegment& wall = truth.walls[w];
          const double t = (v - wall.a).dot(wall.Direction());
          const double s = (v - wall.a).dot(wall.InwardNormal());
          if (s < -kOnWallTolerance || s > wall.band_depth) continue;
          offer(w, v, t, s);
        }
      } else {
        // A leak: charge it to the nearest wall only.
        int nearest = -1;
        double d_best = std::numeric_limits<double>::infinity();
        for (int w = 0; w < n_walls; ++w) {
          const double d = SegmentDistance(v, truth.walls[w].a, truth.walls[w].b);
          if (d < d_best) {
            d_best = d;
            nearest = w;
          }
        }
        if (nearest < 0) continue;
        const WallSegment& wall = truth.walls[nearest];
        offer(nearest, v, (v - wall.a).dot(wall.Direction()),
              (v - wall.a).dot(wall.InwardNormal()));
      }
    }
  }
  for (int w = 0; w < n_walls; ++w) {
    const WallSegment& wall = truth.walls[w];
    AreaError& a = areas[w];
    for (int c = 0; c < a.cells; ++c) {
      BoundaryCell cell;
      cell.t0 = c * cell_len[w];
      cell.t1 = (c + 1) * cell_len[w];
      if (std::isfinite(best[w][c])) {
        cell.point = best_point[w][c];
        cell.offset = best[w][c];
        ++a.boundary_points;
        if (cell.offset < 0.0) ++a.outside_points;
      } else {
        cell.false_point = true;
        cell.offset = wall.band_depth;
        cell.point = wall.a + 0.5 * (cell.t0 + cell.t1) * wall.Direction() +
                     wall.band_depth * wall.InwardNormal();
        ++a.false_points;
      }
      cell.error = std::abs(cell.offset);
      a.ssd += cell.error * cell.error;
      a.max_error = std::max(a.max_error, cell.error);
      a.cell_details.push_back(cell);
    }
    a.mse = a.ssd / a.cells;
  }
  return areas;
}

namespace {
AreaGroupError Sum(const std::vector<AreaError>& areas, bool filter, bool outer) {
  AreaGroupError g;
  for (const AreaError& a : areas) {
    if (filter && a.outer != outer) continue;
    ++g.areas;
    g.cells += a.cells;
    g.boundary_points += a.boundary_points;
    g.false_points += a.false_points;
    g.outside_points += a.outside_points;
    g.ssd += a.ssd;
  }
  g.mse = g.cells > 0 ? g.ssd / g.cells : 0.0;
  return g;
}
}  // namespace

AreaGroupError SumAreas(const std::vector<AreaError>& areas, bool outer) {
  return Sum(areas, true, outer);
}
AreaGroupError SumAllAreas(const std::vector<AreaError>& areas) { return Sum(areas, false, false); }

VolumeMetrics ComputeVolumeMetrics(const FreeSpaceMap& given, const GroundTruth& truth,
                                   const EvaluationOptions& options) {
  options.Validate();
  FreeSpaceMap turned;
  const FreeSpaceMap& map = InTruthFrame(given, truth, &turned);
  VolumeMetrics m;
  m.free_volume = truth.FreeVolume();
  const std::vector<RegionBox> regions = RegionBoxes(map, &m.regions_skipped);
  internal::Rng rng(options.seed);
  const int n = options.samples;

  // Coverage: uniform in the truth's bounds (recomputed, in case the caller did not), conditioned
  // on the free space.
  GroundTruth bounded = truth;
  bounded.UpdateBounds();
  int covered = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x = UniformInBox(rng, bounded.bounds);
    if (!truth.IsFree(x)) continue;
    ++m.coverage_samples_in_free;
    covered += CountContaining(regions, x, true) > 0;
  }
  if (m.coverage_samples_in_free > 0) {
    const double p = static_cast<double>(covered) / m.coverage_samples_in_free;
    m.coverage = p;
    m.coverage_stderr = std::sqrt(p * (1.0 - p) / m.coverage_samples_in_free);
  }

  // Union: Karp-Luby sampling over the region boxes.
  std::vector<double> cumulative;
  double total_box = 0.0;
  for (const RegionBox& r : regions) {
    total_box += r.volume;
    cumulative.push_back(total_box);
  }
  if (!(total_box > 0.0)) return m;
  double W = 0, W2 = 0, Wu = 0, Wu2 = 0, Wd = 0, Wd2 = 0;
  for (int i = 0; i < n; ++i) {
    const double pick = rng.Uniform() * total_box;
    const size_t k = std::min<size_t>(
        regions.size() - 1,
        std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    const Vec3 x = UniformInBox(rng, regions[k].box);
    if (!regions[k].polytope->Contains(x, 0.0)) continue;
    const double w = 1.0 / CountContaining(regions, x, false);
    const bool free = truth.IsFree(x);
    const double dist = free ? 0.0 : truth.DistanceToWalls(x);
    W += w;
    W2 += w * w;
    if (!free) {
      Wu += w;
      Wu2 += w * w;
    }
    if (dist > options.deep_unsafe_depth) {
      Wd += w;
      Wd2 += w * w;
    }
  }
  m.union_samples = n;
  const double mean = W / n;
  m.union_volume = total_box * mean;
  m.union_volume_stderr = total_box * std::sqrt(std::max(0.0, W2 / n - mean * mean) / n);
  if (W > 0.0) {
    // Ratio estimator r = sum(w u) / sum(w); delta-method variance sum(w^2 (u - r)^2) / W^2,
    // expanded for a 0/1 indicator u.
    auto ratio = [&](double Wx, double Wx2, double* r, double* se) {
      *r = Wx / W;
      *se = std::sqrt(std::max(0.0, Wx2 * (1.0 - 2.0 * *r) + *r * *r * W2)) / W;
    };
    ratio(Wu, Wu2, &m.unsafe_share, &m.unsafe_share_stderr);
    ratio(Wd, Wd2, &m.deep_unsafe_share, &m.deep_unsafe_share_stderr);
  }
  m.unsafe_volume = m.unsafe_share * m.union_volume;
  m.deep_unsafe_volume = m.deep_unsafe_share * m.union_volume;
  return m;
}

EvaluationReport Evaluate(const FreeSpaceMap& map, const GroundTruth& truth,
                          const EvaluationOptions& options) {
  options.Validate();
  EvaluationReport report;
  report.world = truth.name;
  report.options = options;
  report.regions = static_cast<int>(map.regions.size());
  for (const Region& r : map.regions) report.vertices += static_cast<int>(RegionVertices(r).size());
  report.areas = ComputeBoundaryErrors(map, truth, options);
  report.outer = SumAreas(report.areas, true);
  report.inner = SumAreas(report.areas, false);
  report.all = SumAllAreas(report.areas);
  report.volume = ComputeVolumeMetrics(map, truth, options);
  return report;
}

}  // namespace navspace
