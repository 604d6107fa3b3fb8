#include "navspace/planning/region_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"
#include "navspace/geometry/vertices.h"

namespace navspace {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// SignedViolationBelow(x, kAboveZero) >= kAboveZero exactly when x lies outside (v > 0).
const double kAboveZero = std::nextafter(0.0, 1.0);

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

void RegionIndexOptions::Validate() const {
  if (!(robot_radius >= 0.0) || !std::isfinite(robot_radius)) {
    throw OptionError("robot_radius", std::to_string(robot_radius), "robot_radius >= 0 and finite");
  }
  if (cell_size && !(*cell_size > 0.0 && std::isfinite(*cell_size))) {
    throw OptionError("cell_size", std::to_string(*cell_size), "cell_size > 0 and finite, or auto");
  }
  if (max_cells < 1 || max_cells > (1L << 26)) {
    throw OptionError("max_cells", std::to_string(max_cells), "1 <= max_cells <= 2^26");
  }
}

RegionIndex::RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options) {
  options.Validate();
  radius_ = options.robot_radius;
  const int n = static_cast<int>(regions.size());
  eroded_.reserve(n);
  usable_.assign(n, 0);
  std::vector<Eigen::AlignedBox3d> boxes(n);
  std::vector<double> smallest_sides;
  for (int i = 0; i < n; ++i) {
    const Region& r = regions[i];
    Eigen::VectorXd b = r.polytope.b();
    b.array() -= radius_;
    eroded_.emplace_back(r.polytope.A(), b);
    if (r.polytope.num_faces() == 0) continue;  // unbounded: never produced by the builder
    // Usable where a ball of the robot's radius fits strictly inside. The radius reported is
    // the one the returned centre achieves, a lower bound even where the solver stops early.
    const double scale = 1.0 + r.ellipsoid.d.cwiseAbs().maxCoeff();
    const ChebyshevBall ball = ComputeChebyshevBall(r.polytope, r.ellipsoid.d, 1e-6 * scale);
    if (!(ball.radius > radius_)) continue;
    Points vertices = r.vertices;
    if (vertices.empty()) vertices = ComputePolytopeMesh(r.polytope, ball.center).vertices;
    for (const Vec3& v : vertices) boxes[i].extend(v);
    if (boxes[i].isEmpty()) continue;
    usable_[i] = 1;
    ++num_usable_;
    bounds_.extend(boxes[i]);
    smallest_sides.push_back(boxes[i].sizes().minCoeff());
  }
  if (num_usable_ == 0) return;

  const Vec3 extent = bounds_.sizes().cwiseMax(1e-12);
  cell_ = options.cell_size.value_or(Median(smallest_sides) / 3.0);
  if (!(cell_ > 0.0)) cell_ = extent.maxCoeff() / 64.0;
  auto cells_for = [&](double c) {
    const Eigen::Array3d d = (extent.array() / c).ceil().max(1.0);
    return d.prod();
  };
  while (cells_for(cell_) > static_cast<double>(options.max_cells)) cell_ *= 1.25;
  dims_ = (extent.array() / cell_).ceil().max(1.0).cast<int>();
  const long num_cells = static_cast<long>(dims_.prod());

  // Rasterise each region's box; keep the cells it can meet, note those it holds.
  std::vector<std::vector<std::pair<double, int>>> lists(num_cells);
  covering_.assign(num_cells, -1);
  std::vector<double> covering_depth(num_cells, -kInf);
  const double h = 0.5 * cell_;
  for (int i = 0; i < n; ++i) {
    if (!usable_[i]) continue;
    const Polytope& P = eroded_[i];
    const Eigen::Array3i lo = ((boxes[i].min() - bounds_.min()).array() / cell_).floor().cast<int>().max(0);
    const Eigen::Array3i hi = ((boxes[i].max() - bounds_.min()).array() / cell_).floor().cast<int>().min(dims_ - 1);
    const Eigen::VectorXd l1 = P.A().cwiseAbs().rowwise().sum();
    for (int z = lo.z(); z <= hi.z(); ++z) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Vec3 centre = bounds_.min() + cell_ * Vec3(x + 0.5, y + 0.5, z + 0.5);
          const Eigen::VectorXd at_centre = P.A() * centre - P.b();
          // Outside a face with all eight corners: the region misses the cell.
          if (((at_centre - h * l1).array() > 0.0).any()) continue;
          const long c = x + static_cast<long>(dims_.x()) * (y + static_cast<long>(dims_.y()) * z);
          const double depth = -at_centre.maxCoeff();
          lists[c].emplace_back(depth, i);
          // All eight corners inside, with a little room for rounding: the cell is inside.
          const double slack = 1e-12 * (1.0 + centre.cwiseAbs().maxCoeff() + cell_);
          if ((at_centre + h * l1).maxCoeff() <= -slack && depth > covering_depth[c]) {
            covering_depth[c] = depth;
            covering_[c] = i;
          }
        }
      }
    }
  }
  start_.assign(num_cells + 1, 0);
  for (long c = 0; c < num_cells; ++c) start_[c + 1] = start_[c] + static_cast<int>(lists[c].size());
  candidates_.reserve(start_.back());
  for (auto& list : lists) {
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
      return a.first > b.first || (a.first == b.first && a.second < b.second);
    });
    for (const auto& [depth, i] : list) candidates_.push_back(i);
  }
}

long RegionIndex::CellOf(const Vec3& x) const {
  if (num_usable_ == 0) return -1;
  const Eigen::Array3d f = (x - bounds_.min()).array() / cell_;
  if (!(f >= 0.0).all() || !f.allFinite()) return -1;
  Eigen::Array3i c = f.floor().cast<int>();
  // The far faces of the grid belong to the last cells.
  for (int k = 0; k < 3; ++k) {
    if (c[k] >= dims_[k]) {
      if (x[k] > bounds_.max()[k]) return -1;
      c[k] = dims_[k] - 1;
    }
  }
  return c.x() + static_cast<long>(dims_.x()) * (c.y() + static_cast<long>(dims_.y()) * c.z());
}

int RegionIndex::Find(const Vec3& x) const {
  const long c = CellOf(x);
  if (c < 0) return -1;
  if (covering_[c] >= 0) return covering_[c];
  for (int k = start_[c]; k < start_[c + 1]; ++k) {
    const int i = candidates_[k];
    if (eroded_[i].SignedViolationBelow(x, kAboveZero) <= 0.0) return i;
  }
  return -1;
}

std::vector<int> RegionIndex::Candidates(const Vec3& x) const {
  const long c = CellOf(x);
  if (c < 0) return {};
  return std::vector<int>(candidates_.begin() + start_[c], candidates_.begin() + start_[c + 1]);
}

double RegionIndex::Clearance(const Vec3& x) const {
  const long c = CellOf(x);
  double best = -kInf;
  if (c >= 0) {
    for (int k = start_[c]; k < start_[c + 1]; ++k) {
      best = std::max(best, -eroded_[candidates_[k]].SignedViolation(x));
    }
  }
  if (best >= 0.0) return best;
  // Outside: each region's largest face violation is a lower bound on the distance to it.
  double lower = kInf;
  for (int i = 0; i < size(); ++i) {
    if (usable_[i]) lower = std::min(lower, eroded_[i].SignedViolation(x));
  }
  return -lower;
}

template <class F>
void RegionIndex::ForCellsOnSegment(const Vec3& p, const Vec3& q, F&& visit) const {
  // The part of the segment inside the grid, then the cells it crosses (Amanatides-Woo).
  const Polytope grid = Polytope::Box(bounds_.min(), bounds_.max());
  double s0, s1;
  if (!grid.ClipSegment(p, q, &s0, &s1)) return;
  const Vec3 d = q - p;
  const Vec3 entry = p + s0 * d;
  Eigen::Array3i c = ((entry - bounds_.min()).array() / cell_).floor().cast<int>();
  c = c.max(0).min(dims_ - 1);
  Eigen::Array3i step;
  Eigen::Array3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    step[k] = d[k] > 0.0 ? 1 : (d[k] < 0.0 ? -1 : 0);
    if (step[k] == 0) {
      t_max[k] = kInf;
      t_delta[k] = kInf;
      continue;
    }
    const double boundary = bounds_.min()[k] + cell_ * (c[k] + (step[k] > 0 ? 1 : 0));
    t_max[k] = (boundary - p[k]) / d[k];
    t_delta[k] = cell_ / std::abs(d[k]);
  }
  for (;;) {
    visit(c.x() + static_cast<long>(dims_.x()) * (c.y() + static_cast<long>(dims_.y()) * c.z()));
    int k;
    t_max.minCoeff(&k);
    if (!(t_max[k] <= s1)) break;
    c[k] += step[k];
    if (c[k] < 0 || c[k] >= dims_[k]) break;
    t_max[k] += t_delta[k];
  }
}

SegmentCover RegionIndex::Cover(const Vec3& p, const Vec3& q) const {
  SegmentCover out;
  const int first = Find(p);
  if (first < 0) return out;
  out.start_inside = true;
  // Convexity: a region holding both ends holds the segment.
  if (eroded_[first].SignedViolationBelow(q, kAboveZero) <= 0.0) {
    out.t = 1.0;
    return out;
  }
  std::vector<int> ids;
  ForCellsOnSegment(p, q, [&](long c) {
    ids.insert(ids.end(), candidates_.begin() + start_[c], candidates_.begin() + start_[c + 1]);
  });
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<std::pair<double, double>> intervals;
  intervals.reserve(ids.size());
  for (int i : ids) {
    double t0, t1;
    if (eroded_[i].ClipSegment(p, q, &t0, &t1)) intervals.emplace_back(t0, t1);
  }
  std::sort(intervals.begin(), intervals.end());
  // p is covered (t0 = 0 for the region found); sweep while the intervals overlap or touch.
  double reach = 0.0;
  for (const auto& [t0, t1] : intervals) {
    if (t0 > reach) break;
    reach = std::max(reach, t1);
  }
  if (reach >= 1.0 && Contains(q)) {
    out.t = 1.0;
    return out;
  }
  // The cut lies on a face plane, where rounding may put the point just outside: step back
  // until the point at t is inside, so that every point of [0, t] answers Contains().
  const Vec3 d = q - p;
  double t = std::min(reach, 1.0);
  double step = 4.0 * std::numeric_limits<double>::epsilon() *
                (1.0 + p.cwiseAbs().maxCoeff() + q.cwiseAbs().maxCoeff()) / std::max(d.norm(), 1e-300);
  for (int k = 0; k < 40 && t > 0.0 && !Contains(p + t * d); ++k) {
    t = std::max(0.0, t - step);
    step *= 4.0;
  }
  out.t = t;
  return out;
}

double DistanceToPolytope(const Polytope& P, const Vec3& x) {
  if (P.SignedViolation(x) <= 0.0) return 0.0;
  const int m = P.num_faces();
  std::vector<Vec3> increments(m, Vec3::Zero());
  Vec3 y = x;
  const double scale = 1.0 + x.cwiseAbs().maxCoeff();
  for (int sweep = 0; sweep < 5000; ++sweep) {
    double moved = 0.0;
    for (int i = 0; i < m; ++i) {
      const Vec3 a = P.A().row(i).transpose();
      const Vec3 z = y + increments[i];
      const Vec3 projected = z - std::max(0.0, a.dot(z) - P.b()(i)) * a;
      increments[i] = z - projected;
      moved = std::max(moved, (projected - y).cwiseAbs().maxCoeff());
      y = projected;
    }
    if (moved <= 1e-12 * scale) break;
  }
  return (y - x).norm();
}

NearestRegion RegionIndex::Nearest(const Vec3& x) const {
  NearestRegion out;
  const int inside = Find(x);
  if (inside >= 0) {
    out.region = inside;
    return out;
  }
  // Lower bounds first; exact distances only while a lower bound can still beat the best.
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < size(); ++i) {
    if (usable_[i]) order.emplace_back(std::max(0.0, eroded_[i].SignedViolation(x)), i);
  }
  std::sort(order.begin(), order.end());
  out.distance = kInf;
  for (const auto& [lower, i] : order) {
    if (lower >= out.distance) break;
    const double d = DistanceToPolytope(eroded_[i], x);
    if (d < out.distance) {
      out.distance = d;
      out.region = i;
    }
  }
  if (out.region < 0) out.distance = 0.0;
  return out;
}

}  // namespace navspace
