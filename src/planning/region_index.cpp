#include "navspace/core/primitives.h"
#include "navspace/planning/region_index.h"

#include "core/parallel_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"
#include "navspace/geometry/vertices.h"

namespace navspace {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

RegionIndex::RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options)
    : RegionIndex(regions, options, nullptr) {}

RegionIndex::RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options,
                         const RegionIndex& previous)
    : RegionIndex(regions, options, &previous) {}

RegionIndex::RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options,
                         const RegionIndex* previous) {
  options.Validate();
  radius_ = options.robot_radius;
  const int n = static_cast<int>(regions.size());
  eroded_.reserve(n);
  usable_.assign(n, 0);
  boxes_.assign(n, Eigen::AlignedBox3d());
  rasters_.assign(n, nullptr);
  std::vector<Eigen::AlignedBox3d>& boxes = boxes_;
  if (previous != nullptr && previous->radius_ != radius_) previous = nullptr;
  // Each region's counterpart in `previous`: the same eroded polytope at the same index or a few
  // away (regions before it blocked or unblocked since), -1 if none.
  constexpr int kMatchWindow = 8;
  std::vector<int> before(n, -1);
  std::vector<double> smallest_sides;
  for (int i = 0; i < n; ++i) {
    const Region& r = regions[i];
    if (r.polytope.num_faces() > 0xffff) {
      throw InputError("region " + std::to_string(i) + " has " +
                       std::to_string(r.polytope.num_faces()) +
                       " faces; the index takes at most 65535 per region");
    }
    Eigen::VectorXd b = r.polytope.b();
    b.array() -= radius_;
    eroded_.emplace_back(r.polytope.A(), b);
    if (r.polytope.num_faces() == 0) continue;  // unbounded: never produced by the builder
    if (previous != nullptr) {
      auto same = [&](int j) {
        if (j < 0 || j >= previous->size()) return false;
        const Polytope& q = previous->eroded_[j];
        return q.num_faces() == eroded_.back().num_faces() && q.b() == eroded_.back().b() &&
               q.A() == eroded_.back().A();
      };
      for (int k = 0; k <= kMatchWindow && before[i] < 0; ++k) {
        if (same(i + k)) {
          before[i] = i + k;
        } else if (k > 0 && same(i - k)) {
          before[i] = i - k;
        }
      }
    }
    if (before[i] >= 0) {
      // The same eroded polytope as in `previous`: its usability and box as found there.
      const int j = before[i];
      if (!previous->usable_[j]) continue;
      boxes[i] = previous->boxes_[j];
      usable_[i] = 1;
      ++num_usable_;
      bounds_.extend(boxes[i]);
      smallest_sides.push_back(boxes[i].sizes().minCoeff());
      continue;
    }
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

  // The cell: where automatic, a sixth of the median smallest side rounded down to a power of
  // 2^(1/4) (so it stays put while a live map's regions change a little; down, so queries test
  // no more planes than at the sixth itself), coarsened by 1.25 while the grid has too many
  // cells. The grid is anchored at multiples of the cell: a region's cells do not depend on the
  // others.
  const Vec3 extent = bounds_.sizes().cwiseMax(1e-12);
  if (options.cell_size) {
    cell_ = *options.cell_size;
  } else {
    // A sixth that is 0 or not finite comes out 0, infinite or NaN: the line below then.
    cell_ = std::exp2(std::floor(4.0 * std::log2(Median(smallest_sides) / 6.0)) / 4.0);
  }
  if (!(cell_ > 0.0) || !std::isfinite(cell_)) cell_ = extent.maxCoeff() / 64.0;
  auto grid = [&](double c, long long* origin, Eigen::Array3i* dims) {
    double total = 1.0;
    for (int k = 0; k < 3; ++k) {
      const double lo = std::floor(bounds_.min()[k] / c), hi = std::floor(bounds_.max()[k] / c);
      total *= hi - lo + 1.0;
      if (origin != nullptr) {
        origin[k] = static_cast<long long>(lo);
        (*dims)[k] = static_cast<int>(hi - lo + 1.0);
      }
    }
    return total;
  };
  // Absolute cell coordinates stay exact integers in doubles (and in long long) up to 2^50.
  const double farthest =
      std::max(bounds_.min().cwiseAbs().maxCoeff(), bounds_.max().cwiseAbs().maxCoeff());
  cell_ = std::max(cell_, std::ldexp(farthest, -50));
  // However coarse, an anchored grid can keep 2 cells an axis (one each side of a multiple of the
  // cell): it stops there, at most 8 cells whatever max_cells says.
  while (grid(cell_, nullptr, nullptr) > static_cast<double>(options.max_cells) &&
         cell_ < 2.0 * extent.maxCoeff()) {
    cell_ *= 1.25;
  }
  grid(cell_, origin_, &dims_);
  const long num_cells = static_cast<long>(dims_.prod());

  // Rasterise each region's box (regions in parallel, each into its own raster): keep the cells
  // it can meet with the faces whose planes cross them (a face with the whole cell inside cannot
  // reject a point of the cell). A region the previous index had, with the same cell, keeps its
  // raster.
  const bool same_cell = previous != nullptr && previous->cell_ == cell_;
  const double h = 0.5 * cell_;
  internal::ParallelFor(static_cast<size_t>(n), 0, [&](size_t region) {
    const int i = static_cast<int>(region);
    if (!usable_[i]) return;
    if (same_cell && before[i] >= 0 && previous->rasters_[before[i]] != nullptr) {
      rasters_[i] = previous->rasters_[before[i]];
      return;
    }
    const Polytope& P = eroded_[i];
    const int nf = P.num_faces();
    NAVSPACE_DEMAND(nf <= 0x10000, "a region has at most 65535 faces");
    long long lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = static_cast<long long>(std::floor(boxes[i].min()[k] / cell_));
      hi[k] = static_cast<long long>(std::floor(boxes[i].max()[k] / cell_));
    }
    const Eigen::VectorXd l1 = P.A().cwiseAbs().rowwise().sum();
    std::vector<double> at(nf);
    auto out = std::make_shared<Raster>();
    for (long long z = lo[2]; z <= hi[2]; ++z) {
      for (long long y = lo[1]; y <= hi[1]; ++y) {
        for (long long x = lo[0]; x <= hi[0]; ++x) {
          const Vec3 centre =
              cell_ * Vec3(static_cast<double>(x) + 0.5, static_cast<double>(y) + 0.5,
                           static_cast<double>(z) + 0.5);
          // Outside a face with all eight corners: the region misses the cell.
          bool misses = false;
          double worst = -std::numeric_limits<double>::infinity();
          for (int f = 0; f < nf; ++f) {
            at[f] = P.A().row(f).dot(centre) - P.b()(f);
            if (at[f] - h * l1(f) > 0.0) {
              misses = true;
              break;
            }
            worst = std::max(worst, at[f]);
          }
          if (misses) continue;
          RasterEntry e{x, y, z, -worst, static_cast<int>(out->faces.size()), 0};
          // A face keeps the whole cell inside where all eight corners are, with a little room
          // for rounding; the others are the ones a point of the cell must be tested against.
          const double slack = 1e-12 * (1.0 + centre.cwiseAbs().maxCoeff() + cell_);
          for (int f = 0; f < nf; ++f) {
            if (at[f] + h * l1(f) > -slack) out->faces.push_back(static_cast<std::uint16_t>(f));
          }
          e.face_count = static_cast<int>(out->faces.size()) - e.face_begin;
          out->entries.push_back(e);
        }
      }
    }
    rasters_[i] = std::move(out);
  });
  // Packed per cell, regions in order (the index does not depend on the thread count): entries
  // (region, first plane), a region holding the whole cell first, the others deepest at the cell
  // centre first; the crossing planes of each entry contiguous.
  auto cell_of = [&](const RasterEntry& e) {
    return (e.x - origin_[0]) +
           static_cast<long long>(dims_.x()) *
               ((e.y - origin_[1]) + static_cast<long long>(dims_.y()) * (e.z - origin_[2]));
  };
  cell_begin_.assign(num_cells + 1, 0);
  for (int i = 0; i < n; ++i) {
    if (rasters_[i] == nullptr) continue;
    for (const RasterEntry& e : rasters_[i]->entries) ++cell_begin_[cell_of(e) + 1];
  }
  for (long c = 0; c < num_cells; ++c) cell_begin_[c + 1] += cell_begin_[c];
  // The sort keys by value (a region holding the cell, depth, region), not through the rasters.
  struct Slot {
    bool holds;
    double depth;
    int region;
    const RasterEntry* entry;
  };
  std::vector<Slot> by_cell(cell_begin_.back());
  {
    std::vector<int> fill(cell_begin_.begin(), cell_begin_.end() - 1);
    for (int i = 0; i < n; ++i) {
      if (rasters_[i] == nullptr) continue;
      for (const RasterEntry& e : rasters_[i]->entries) {
        by_cell[fill[cell_of(e)]++] = {e.face_count == 0, e.depth, i, &e};
      }
    }
  }
  region_plane_begin_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    region_plane_begin_[i] = static_cast<int>(planes_.size());
    if (!usable_[i]) continue;
    const Polytope& P = eroded_[i];
    for (int f = 0; f < P.num_faces(); ++f) {
      planes_.push_back({P.A()(f, 0), P.A()(f, 1), P.A()(f, 2), P.b()(f)});
    }
  }
  region_plane_begin_[n] = static_cast<int>(planes_.size());
  entries_.reserve(cell_begin_.back() + 1);
  for (long c = 0; c < num_cells; ++c) {
    const auto first = by_cell.begin() + cell_begin_[c],
               last = by_cell.begin() + cell_begin_[c + 1];
    std::sort(first, last, [](const Slot& a, const Slot& b) {
      if (a.holds != b.holds) return a.holds;
      return a.depth > b.depth || (a.depth == b.depth && a.region < b.region);
    });
    for (auto it = first; it != last; ++it) {
      const RasterEntry& e = *it->entry;
      entries_.push_back({it->region, static_cast<int>(plane_ids_.size())});
      const std::vector<std::uint16_t>& faces = rasters_[it->region]->faces;
      plane_ids_.insert(plane_ids_.end(), faces.begin() + e.face_begin,
                        faces.begin() + e.face_begin + e.face_count);
    }
  }
  entries_.push_back({-1, static_cast<int>(plane_ids_.size())});  // sentinel
  if (same_cell) {
    for (int i = 0; i < n; ++i) {
      num_reused_ +=
          before[i] >= 0 && rasters_[i] != nullptr && rasters_[i] == previous->rasters_[before[i]];
    }
  }
}

bool RegionIndex::CellsOf(const Vec3& x, long c[3]) const {
  if (num_usable_ == 0) return false;
  for (int k = 0; k < 3; ++k) {
    // The cell as the raster numbers it: floor(x / cell), from the grid's first.
    const double f = std::floor(x[k] / cell_) - static_cast<double>(origin_[k]);
    if (!(f >= 0.0)) return false;  // below the grid, or NaN
    if (!(f < dims_[k])) return false;
    c[k] = static_cast<long>(f);
  }
  return true;
}

long RegionIndex::CellOf(const Vec3& x) const {
  long c[3];
  if (!CellsOf(x, c)) return -1;
  return c[0] + static_cast<long>(dims_.x()) * (c[1] + static_cast<long>(dims_.y()) * c[2]);
}

bool RegionIndex::InsideEntry(int e, const Vec3& x) const {
  const Plane* planes = planes_.data() + region_plane_begin_[entries_[e].region];
  for (int j = entries_[e].plane_begin; j < entries_[e + 1].plane_begin; ++j) {
    const Plane& h = planes[plane_ids_[j]];
    if (h.a0 * x.x() + h.a1 * x.y() + h.a2 * x.z() - h.b > 0.0) return false;
  }
  return true;
}

int RegionIndex::Find(const Vec3& x) const {
  const long c = CellOf(x);
  if (c < 0) return -1;
  for (int e = cell_begin_[c]; e < cell_begin_[c + 1]; ++e) {
    if (InsideEntry(e, x)) return entries_[e].region;
  }
  return -1;
}

std::vector<int> RegionIndex::Candidates(const Vec3& x) const {
  const long c = CellOf(x);
  if (c < 0) return {};
  std::vector<int> out;
  for (int e = cell_begin_[c]; e < cell_begin_[c + 1]; ++e) out.push_back(entries_[e].region);
  return out;
}

double RegionIndex::Clearance(const Vec3& x) const {
  if (!x.allFinite()) return -kInf;
  const long c = CellOf(x);
  double best = -kInf;
  if (c >= 0) {
    for (int e = cell_begin_[c]; e < cell_begin_[c + 1]; ++e) {
      best = std::max(best, -eroded_[entries_[e].region].SignedViolation(x));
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

SegmentCover RegionIndex::Cover(const Vec3& p, const Vec3& q) const {
  SegmentCover out;
  const double reach = Reach(p, q, &out.start_inside);
  if (!out.start_inside) return out;
  if (reach >= 1.0 && Contains(q)) {
    out.t = 1.0;
    return out;
  }
  // The cut lies on a face plane, where rounding may put the point just outside: step back
  // until the point at t is inside, so that every point of [0, t] answers Contains().
  const Vec3 d = q - p;
  double t = std::min(reach, 1.0);
  double step = 4.0 * std::numeric_limits<double>::epsilon() *
                (1.0 + p.cwiseAbs().maxCoeff() + q.cwiseAbs().maxCoeff()) /
                std::max(d.norm(), 1e-300);
  for (int k = 0; k < 40 && t > 0.0 && !Contains(p + t * d); ++k) {
    t = std::max(0.0, t - step);
    step *= 4.0;
  }
  out.t = t;
  return out;
}

bool RegionIndex::SegmentInside(const Vec3& p, const Vec3& q) const {
  // The end first: most rejected segments end outside, and that costs one cell to tell.
  if (!Contains(q)) return false;
  bool start_inside = false;
  return Reach(p, q, &start_inside) >= 1.0 && start_inside;
}

double RegionIndex::Reach(const Vec3& p, const Vec3& q, bool* start_inside) const {
  *start_inside = false;
  long first[3];
  if (!CellsOf(p, first) || Find(p) < 0) return 0.0;
  *start_inside = true;
  // Walk the cells the segment crosses (Amanatides-Woo). Within a cell, a region's part of the
  // segment is cut by the planes that cross the cell only (its other faces hold the whole
  // cell), so each listed region gives one exact interval cheaply; the covered prefix grows
  // through them, and a cell whose portion it cannot cover ends it.
  const Vec3 d = q - p;
  Eigen::Array3i c(static_cast<int>(first[0]), static_cast<int>(first[1]),
                   static_cast<int>(first[2]));
  Eigen::Array3i step;
  Eigen::Array3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    step[k] = d[k] > 0.0 ? 1 : (d[k] < 0.0 ? -1 : 0);
    if (step[k] == 0) {
      t_max[k] = kInf;
      t_delta[k] = kInf;
      continue;
    }
    const double boundary =
        cell_ * (static_cast<double>(origin_[k] + c[k]) + (step[k] > 0 ? 1.0 : 0.0));
    t_max[k] = (boundary - p[k]) / d[k];
    t_delta[k] = cell_ / std::abs(d[k]);
  }
  double ta = 0.0, reach = 0.0;
  for (;;) {
    int axis;
    const double tb = std::min(1.0, t_max.minCoeff(&axis));
    const long cell =
        c.x() + static_cast<long>(dims_.x()) * (c.y() + static_cast<long>(dims_.y()) * c.z());
    // Passes over the cell's entries until the portion [ta, tb] is covered or nothing grows.
    for (bool grew = true; grew && reach < tb;) {
      grew = false;
      for (int e = cell_begin_[cell]; e < cell_begin_[cell + 1] && reach < tb; ++e) {
        double lo = ta, hi = tb;
        const Plane* planes = planes_.data() + region_plane_begin_[entries_[e].region];
        for (int j = entries_[e].plane_begin; j < entries_[e + 1].plane_begin && lo <= hi; ++j) {
          const Plane& h = planes[plane_ids_[j]];
          const double den = h.a0 * d.x() + h.a1 * d.y() + h.a2 * d.z();
          const double num = h.b - (h.a0 * p.x() + h.a1 * p.y() + h.a2 * p.z());
          if (den > 0.0) {
            hi = std::min(hi, num / den);
          } else if (den < 0.0) {
            lo = std::max(lo, num / den);
          } else if (num < 0.0) {
            hi = -kInf;
          }
        }
        if (lo <= reach && hi > reach) {
          reach = hi;
          grew = true;
        }
      }
    }
    if (reach < tb || tb >= 1.0) return reach;
    // Into the next cell; leaving the grid leaves every region.
    c[axis] += step[axis];
    if (c[axis] < 0 || c[axis] >= dims_[axis]) return reach;
    t_max[axis] += t_delta[axis];
    ta = tb;
  }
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
  if (!x.allFinite()) {
    out.distance = kInf;
    return out;
  }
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
  if (out.region < 0) out.distance = kInf;
  return out;
}

}  // namespace navspace
