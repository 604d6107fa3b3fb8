#include "navspace/core/primitives.h"
#include "navspace/carving/observed_free.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <unordered_map>
#include <unordered_set>

#include "core/kdtree_internal.h"
#include "core/open_table_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/error.h"
#include "core/path_internal.h"
#include "carving/observed_free_internal.h"

namespace navspace {
namespace {

// A cell of the carve's 3-D grid: floor(coordinate / cell) along e1, e2 and up about the origin.
using Cell = std::array<long long, 3>;

// Cells beyond this many from the origin are not traversed (a ray there is not cast): far past
// any map (about 1e8 map units at a 0.1 cell), and within the 32 bits a column key gives each
// index.
constexpr double kMaxCellIndex = 1073741824.0;  // 2^30

struct CellHash {
  size_t operator()(const Cell& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(c[1]) * 0xC2B2AE3D27D4EB4FULL + (h >> 29);
    h ^= static_cast<std::uint64_t>(c[2]) * 0x165667B19E3779F9ULL + (h >> 32);
    return static_cast<size_t>(h);
  }
};

}  // namespace

namespace internal {

// The cells holding a kept point: a bitmap over their bounding box where that is at most 2^27
// cells (16 MiB), else a hash set. Lookups are const and thread safe.
class OccupiedCells {
 public:
  explicit OccupiedCells(const std::vector<Cell>& cells) {
    if (cells.empty()) return;
    lo_ = hi_ = cells.front();
    for (const Cell& k : cells) {
      for (int d = 0; d < 3; ++d) {
        lo_[d] = std::min(lo_[d], k[d]);
        hi_[d] = std::max(hi_[d], k[d]);
      }
    }
    double total = 1.0;
    for (int d = 0; d < 3; ++d) {
      size_[d] = static_cast<size_t>(hi_[d] - lo_[d]) + 1;
      total *= static_cast<double>(hi_[d] - lo_[d]) + 1.0;
    }
    stride_[0] = 1;
    stride_[1] = static_cast<long long>(size_[0]);
    stride_[2] = static_cast<long long>(size_[0] * size_[1]);
    if (total <= static_cast<double>(size_t{1} << 27)) {
      bits_.assign(size_[0] * size_[1] * size_[2], false);
      for (const Cell& k : cells) bits_[Index(k)] = true;
    } else {
      set_.insert(cells.begin(), cells.end());
    }
  }
  // A cell walked one axis step at a time, its bitmap index kept up to date (a ray's cells are
  // looked up without recomputing the index or re-checking the untouched axes).
  struct Cursor {
    Cell cell;
    long long index = 0;  // into the bitmap where `outside` is 0
    int outside = 0;      // axes on which `cell` is beyond the bitmap's box
  };
  Cursor Start(const Cell& c) const {
    Cursor k{c, 0, 0};
    for (int d = 0; d < 3; ++d) {
      k.outside += !(c[d] >= lo_[d] && c[d] <= hi_[d]);
      k.index += (c[d] - lo_[d]) * stride_[d];  // the same linear index outside the box too
    }
    return k;
  }
  void Step(Cursor* k, int axis, int step) const {
    const bool was_in = k->cell[axis] >= lo_[axis] && k->cell[axis] <= hi_[axis];
    k->cell[axis] += step;
    const bool is_in = k->cell[axis] >= lo_[axis] && k->cell[axis] <= hi_[axis];
    k->outside += static_cast<int>(was_in) - static_cast<int>(is_in);
    k->index += step * stride_[axis];
  }
  bool Contains(const Cursor& k) const {
    if (bits_.empty()) return !set_.empty() && set_.count(k.cell) > 0;
    return k.outside == 0 && bits_[static_cast<size_t>(k.index)];
  }
  // Whether every cell of the box [a, b] (per axis, either order) is in the bitmap.
  bool BitmapHolds(const Cell& a, const Cell& b) const {
    if (bits_.empty()) return false;
    for (int d = 0; d < 3; ++d) {
      if (std::min(a[d], b[d]) < lo_[d] || std::max(a[d], b[d]) > hi_[d]) return false;
    }
    return true;
  }
  long long Stride(int axis) const { return stride_[axis]; }
  bool Bit(long long index) const { return bits_[static_cast<size_t>(index)]; }

 private:
  size_t Index(const Cell& k) const {
    return (static_cast<size_t>(k[2] - lo_[2]) * size_[1] + static_cast<size_t>(k[1] - lo_[1])) *
               size_[0] +
           static_cast<size_t>(k[0] - lo_[0]);
  }
  Cell lo_{}, hi_{};
  size_t size_[3] = {0, 0, 0};
  long long stride_[3] = {0, 0, 0};
  std::vector<bool> bits_;
  std::unordered_set<Cell, CellHash> set_;
};

}  // namespace internal

namespace {

using internal::OccupiedCells;

// Whether a point (carve-frame coordinates) lies within kMaxCellIndex cells of the origin.
bool WithinGrid(const Vec3& local, double cell) {
  return (local / cell).cwiseAbs().maxCoeff() < kMaxCellIndex;
}

Cell CellOf(const Vec3& local, double cell) {
  return {static_cast<long long>(std::floor(local.x() / cell)),
          static_cast<long long>(std::floor(local.y() / cell)),
          static_cast<long long>(std::floor(local.z() / cell))};
}

enum class RayResult { kClear, kBlocked, kNotCast };

// How TraceRay looks a ray's cells up as it walks. Inside the bitmap's box (the usual case) the
// index moves by one stride per step; elsewhere (a ray leaving the box, or the hash set) a cursor
// keeps count of the axes outside it.
class BitmapWalk {
 public:
  BitmapWalk(const OccupiedCells& occupied, const Cell& start, const int step[3])
      : occupied_(occupied),
        index_(occupied.Start(start).index),
        jump_{step[0] * occupied.Stride(0), step[1] * occupied.Stride(1),
              step[2] * occupied.Stride(2)} {}
  bool Occupied() const { return occupied_.Bit(index_); }
  void Step(bool x, bool y) { index_ += x ? jump_[0] : (y ? jump_[1] : jump_[2]); }

 private:
  const OccupiedCells& occupied_;
  long long index_;
  long long jump_[3];
};

class CursorWalk {
 public:
  CursorWalk(const OccupiedCells& occupied, const Cell& start, const int step[3])
      : occupied_(occupied), k_(occupied.Start(start)), step_{step[0], step[1], step[2]} {}
  bool Occupied() const { return occupied_.Contains(k_); }
  void Step(bool x, bool y) {
    const int axis = x ? 0 : (y ? 1 : 2);
    occupied_.Step(&k_, axis, step_[axis]);
  }

 private:
  const OccupiedCells& occupied_;
  OccupiedCells::Cursor k_;
  int step_[3];
};

// The walk itself, in scalars and selects rather than arrays and branches: the axis a ray steps
// next follows no pattern a branch predictor learns. `t` are the ray parameters of the next
// boundary per axis, kFar for an axis already at the end cell's.
constexpr double kFar = 1e300;  // finite, so no inf - inf

template <class Walk>
RayResult WalkRay(Walk walk, const Cell& start, const Cell& end, const int step[3],
                  const double t[3], const double dt[3], long long remaining, long long z_lo,
                  long long z_hi, std::vector<long long>* columns, std::vector<long long>* outside,
                  Cell* blocker) {
  long long cx = start[0], cy = start[1], cz = start[2];
  double tx = t[0], ty = t[1], tz = t[2];
  long long last = 0, last_outside = 0;
  bool have_last = false, have_outside = false;
  for (; remaining > 0; --remaining) {
    if (walk.Occupied()) {
      if (blocker != nullptr) *blocker = {cx, cy, cz};
      return RayResult::kBlocked;
    }
    if (cz >= z_lo && cz <= z_hi) {
      const long long column = ObservedFreeMap::Key(static_cast<long>(cx), static_cast<long>(cy));
      if (!have_last || column != last) {
        columns->push_back(column);
        last = column;
        have_last = true;
      }
    } else if (outside != nullptr) {
      const long long column = ObservedFreeMap::Key(static_cast<long>(cx), static_cast<long>(cy));
      if (!have_outside || column != last_outside) {
        outside->push_back(column);
        last_outside = column;
        have_outside = true;
      }
    }
    const bool x = tx <= ty && tx <= tz;
    const bool y = !x && ty <= tz;
    const bool z = !x && !y;
    cx += x ? step[0] : 0;
    cy += y ? step[1] : 0;
    cz += z ? step[2] : 0;
    walk.Step(x, y);
    tx = x ? (cx == end[0] ? kFar : tx + dt[0]) : tx;
    ty = y ? (cy == end[1] ? kFar : ty + dt[1]) : ty;
    tz = z ? (cz == end[2] ? kFar : tz + dt[2]) : tz;
  }
  return RayResult::kClear;
}

// Traces the segment a -> b (carve-frame coordinates) cell by cell, from a's cell up to but not
// including b's (the cell holding the ray's end may reach past the surface), by a 3-D digital
// differential analyser: one step per cell boundary crossed, each axis stepped at most as far as
// b's cell, so the walk ends exactly there. kBlocked at the first cell holding a kept point; else
// kClear with `columns` the columns (ObservedFreeMap keys) of the cells whose centre height
// index lies in [z_lo, z_hi], consecutive repeats once. kNotCast where an end lies beyond
// kMaxCellIndex cells or is not finite. Where given, `outside` gets (appended) the columns of the
// cells outside that range a clear ray crossed, and `blocker` a blocked ray's occupied cell.
RayResult TraceRay(const Vec3& a, const Vec3& b, double cell, const OccupiedCells& occupied,
                   long long z_lo, long long z_hi, std::vector<long long>* columns,
                   std::vector<long long>* outside = nullptr, Cell* blocker = nullptr) {
  columns->clear();
  const size_t outside_before = outside != nullptr ? outside->size() : 0;
  if (!WithinGrid(a, cell) || !WithinGrid(b, cell)) return RayResult::kNotCast;
  const Vec3 ga = a / cell, gb = b / cell;
  const Vec3 d = gb - ga;
  Cell c, end;
  int step[3];
  double t[3], dt[3];
  long long remaining = 0;
  for (int i = 0; i < 3; ++i) {
    c[i] = static_cast<long long>(std::floor(ga[i]));
    end[i] = static_cast<long long>(std::floor(gb[i]));
    remaining += end[i] > c[i] ? end[i] - c[i] : c[i] - end[i];
    if (end[i] > c[i]) {
      step[i] = 1;
      dt[i] = 1.0 / d[i];
      t[i] = (static_cast<double>(c[i]) + 1.0 - ga[i]) * dt[i];
    } else if (end[i] < c[i]) {
      step[i] = -1;
      dt[i] = -1.0 / d[i];
      t[i] = (ga[i] - static_cast<double>(c[i])) * dt[i];
    } else {  // already at the end cell's index: steps no more
      step[i] = 0;
      dt[i] = 0.0;
      t[i] = kFar;
    }
  }
  const RayResult result = occupied.BitmapHolds(c, end)
                               ? WalkRay(BitmapWalk(occupied, c, step), c, end, step, t, dt,
                                         remaining, z_lo, z_hi, columns, outside, blocker)
                               : WalkRay(CursorWalk(occupied, c, step), c, end, step, t, dt,
                                         remaining, z_lo, z_hi, columns, outside, blocker);
  if (result == RayResult::kBlocked && outside != nullptr) outside->resize(outside_before);
  return result;
}

// A column key's slot in the open-addressing tables below.
size_t ColumnHash(long long k) {
  const std::uint64_t h = static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ULL;
  return static_cast<size_t>(h ^ (h >> 31));
}

// The columns one point's rays cross, each once, with up to two different viewpoints of those
// rays, in the order first crossed: an open-addressing table cleared per point by a stamp.
class PointColumns {
 public:
  struct Entry {
    long long column;
    int viewers[2];
  };
  void Clear() {
    entries_.clear();
    if (++stamp_ == 0) {  // wrapped: forget every slot
      for (Slot& s : slots_) s.stamp = 0;
      stamp_ = 1;
    }
  }
  void Add(long long column, int viewer) {
    if (2 * (entries_.size() + 1) > slots_.size()) Grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = ColumnHash(column) & mask;; i = (i + 1) & mask) {
      Slot& s = slots_[i];
      if (s.stamp != stamp_) {
        s = {column, stamp_, static_cast<int>(entries_.size())};
        entries_.push_back({column, {viewer, -1}});
        return;
      }
      if (s.column == column) {
        Entry& e = entries_[static_cast<size_t>(s.entry)];
        if (e.viewers[1] < 0 && viewer != e.viewers[0]) e.viewers[1] = viewer;
        return;
      }
    }
  }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  struct Slot {
    long long column = 0;
    std::uint32_t stamp = 0;
    int entry = 0;
  };
  void Grow() {
    slots_.assign(std::max<size_t>(1024, 2 * slots_.size()), Slot{});
    ++stamp_;
    if (stamp_ == 0) stamp_ = 1;
    const size_t mask = slots_.size() - 1;
    for (size_t e = 0; e < entries_.size(); ++e) {
      size_t i = ColumnHash(entries_[e].column) & mask;
      while (slots_[i].stamp == stamp_) i = (i + 1) & mask;
      slots_[i] = {entries_[e].column, stamp_, static_cast<int>(e)};
    }
  }
  std::vector<Slot> slots_;
  std::uint32_t stamp_ = 1;
  std::vector<Entry> entries_;
};

// A set of column keys, open addressing: the merge's test of whether a column is marked yet, some
// five times as fast as the map's own set (which then sees each column once). Keys are never
// kEmpty (a column index is below 2^30 in magnitude).
class ColumnSet {
 public:
  explicit ColumnSet(size_t expected) {
    slots_.assign(internal::OpenTableCapacity(expected, 1024), kEmpty);
  }
  // True iff `column` was not in the set.
  bool Insert(long long column) {
    if (2 * (size_ + 1) > slots_.size()) Grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = ColumnHash(column) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == column) return false;
      if (slots_[i] == kEmpty) {
        slots_[i] = column;
        ++size_;
        return true;
      }
    }
  }

 private:
  static constexpr long long kEmpty = std::numeric_limits<long long>::min();
  void Grow() {
    std::vector<long long> old(2 * slots_.size(), kEmpty);
    old.swap(slots_);
    size_ = 0;
    for (const long long k : old) {
      if (k != kEmpty) Insert(k);
    }
  }
  std::vector<long long> slots_;
  size_t size_ = 0;
};

// Candidate viewpoints along the path: one every `spacing` of path length, interpolated between
// the poses (positions linearly, orientations by slerp), plus every pose that has turned more
// than 15 degrees since the last viewpoint (turning on the spot). A keyframe file and a 30 Hz
// file of the same drive give much the same viewpoints. `arc` gets each one's path length.
Trajectory Viewpoints(const Trajectory& trajectory, double spacing, std::vector<double>* arc) {
  const double cos_turn = std::cos(15.0 * kDegree);
  // At most about a million viewpoints, whatever the path's length against the spacing.
  double total = 0.0;
  for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
    total += (trajectory[i + 1].position - trajectory[i].position).norm();
  }
  spacing = std::max(spacing, total * 1e-6);
  Trajectory out;
  auto add = [&](const Pose& p, double s) {
    out.push_back(p);
    arc->push_back(s);
  };
  add(trajectory.front(), 0.0);
  double s = 0.0;         // path length at pose i
  double next = spacing;  // path length of the next interpolated viewpoint
  for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
    const Pose& a = trajectory[i];
    const Pose& b = trajectory[i + 1];
    const double length = (b.position - a.position).norm();
    for (; next < s + length; next += spacing) {
      const double t = (next - s) / length;
      Pose p;
      p.timestamp = a.timestamp + t * (b.timestamp - a.timestamp);
      p.position = a.position + t * (b.position - a.position);
      p.has_orientation = a.has_orientation && b.has_orientation;
      if (p.has_orientation) p.orientation = a.orientation.slerp(t, b.orientation);
      add(p, next);
    }
    s += length;
    const Pose& last = out.back();
    const bool turned =
        b.has_orientation && last.has_orientation &&
        (b.orientation * Vec3::UnitZ()).dot(last.orientation * Vec3::UnitZ()) < cos_turn;
    if (turned || i + 2 == trajectory.size()) add(b, s);
  }
  return out;
}

// Viewers of points that the input names none for, by geometry over the whole path: for each
// kept point, the viewpoints within `max_range` that have it inside the field-of-view cone, of
// which at most `max_inferred_viewers` spread evenly along the path length they cover.
// Observation::pose indexes `viewpoints`.
std::vector<Observation> InferViewers(const Points& points, const std::vector<int>& kept,
                                      const Trajectory& viewpoints, const std::vector<double>& arc,
                                      const ObservedFreeOptions& options, double max_range,
                                      ObservedFreeReport* report) {
  Points positions, axes;  // optical axes in the map frame; zero where a pose has no orientation
  positions.reserve(viewpoints.size());
  axes.reserve(viewpoints.size());
  for (const Pose& p : viewpoints) {
    positions.push_back(p.position);
    axes.push_back(p.has_orientation ? Vec3(p.orientation * Vec3::UnitZ()) : Vec3::Zero());
  }
  const internal::KdTree pose_tree(positions);
  const double cos_half_fov = std::cos(0.5 * options.field_of_view_deg * kPi / 180.0);
  const size_t max_viewers = static_cast<size_t>(options.max_inferred_viewers);

  std::vector<std::vector<Observation>> per_point(kept.size());
  internal::ParallelFor(kept.size(), internal::ResolveThreads(options.num_threads), [&](size_t k) {
    const int point = kept[k];
    const Vec3& x = points[point];
    std::vector<int> in_view;  // indices into viewpoints, by path length
    for (int c : pose_tree.WithinRadius(x, max_range)) {
      const Vec3 v = x - positions[c];
      if (!(v.squaredNorm() > 0.0)) continue;
      if (!axes[c].isZero() && !(axes[c].dot(v) >= cos_half_fov * v.norm())) continue;
      in_view.push_back(c);
    }
    std::sort(in_view.begin(), in_view.end());
    std::vector<Observation>& out = per_point[k];
    if (in_view.size() <= max_viewers) {
      for (int c : in_view) out.push_back({c, point});
      return;
    }
    // Evenly spread targets along the covered path length; the candidate nearest each.
    const double s0 = arc[in_view.front()], s1 = arc[in_view.back()];
    size_t j = 0;
    int previous = -1;
    for (size_t t = 0; t < max_viewers; ++t) {
      const double target = max_viewers == 1 ? 0.5 * (s0 + s1)
                                             : s0 + (s1 - s0) * static_cast<double>(t) /
                                                        static_cast<double>(max_viewers - 1);
      while (j + 1 < in_view.size() &&
             std::abs(arc[in_view[j + 1]] - target) <= std::abs(arc[in_view[j]] - target)) {
        ++j;
      }
      if (in_view[j] == previous) continue;
      previous = in_view[j];
      out.push_back({in_view[j], point});
    }
  });
  std::vector<Observation> inferred;
  for (const auto& v : per_point) {
    inferred.insert(inferred.end(), v.begin(), v.end());
    report->points_with_inferred_viewers += !v.empty();
  }
  report->inferred_observations = static_cast<int>(inferred.size());
  report->candidate_viewers = static_cast<int>(viewpoints.size());
  return inferred;
}

}  // namespace

ObservedFreeMap::ObservedFreeMap(const Vec3& origin, const Vec3& up, double cell,
                                 double floor_height, double ceiling_height)
    : origin_(origin),
      up_(up.normalized()),
      cell_(cell),
      floor_(floor_height),
      ceiling_(ceiling_height) {
  e1_ = up_.unitOrthogonal();
  e2_ = up_.cross(e1_);
}

std::pair<long, long> ObservedFreeMap::ColumnOf(const Vec3& x) const {
  const Vec3 d = x - origin_;
  return {static_cast<long>(std::floor(e1_.dot(d) / cell_)),
          static_cast<long>(std::floor(e2_.dot(d) / cell_))};
}

ObservedFreeMap::Column ObservedFreeMap::state(long i, long j) const {
  return free_.count(Key(i, j)) ? Column::kFree : Column::kUnknown;
}

void ObservedFreeMap::MarkFree(long i, long j) {
  if (free_.insert(Key(i, j)).second) free_cells_.emplace_back(i, j);
}

void ObservedFreeMap::MarkFreeKey(long long key) {
  if (free_.insert(key).second) {
    free_cells_.emplace_back(static_cast<long>(key >> 32),
                             static_cast<long>(static_cast<std::int32_t>(key & 0xffffffffLL)));
  }
}

namespace {

// The free columns as a bitmap over their bounding rectangle grown by two columns (so every
// neighbour of a frontier column is inside), where that is at most 2^26 columns; else the map's
// own set answers.
class FreeLookup {
 public:
  FreeLookup(const std::vector<std::pair<long, long>>& free,
             const std::unordered_set<long long>& set)
      : set_(set) {
    if (free.empty()) return;
    long i0 = free[0].first, i1 = i0, j0 = free[0].second, j1 = j0;
    for (const auto& [i, j] : free) {
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
    const double w = static_cast<double>(i1 - i0) + 5.0, h = static_cast<double>(j1 - j0) + 5.0;
    if (w * h > static_cast<double>(1L << 26)) return;
    i0_ = i0 - 2;
    j0_ = j0 - 2;
    width_ = static_cast<long>(w);
    bits_.assign(static_cast<size_t>(w * h), 0);
    for (const auto& [i, j] : free) bits_[Index(i, j)] = 1;
  }
  // For i, j within two columns of a free one (the only ones asked).
  bool Free(long i, long j) const {
    if (bits_.empty()) return set_.count(ObservedFreeMap::Key(i, j)) > 0;
    return bits_[Index(i, j)] != 0;
  }

 private:
  size_t Index(long i, long j) const {
    return static_cast<size_t>(j - j0_) * static_cast<size_t>(width_) +
           static_cast<size_t>(i - i0_);
  }
  const std::unordered_set<long long>& set_;
  long i0_ = 0, j0_ = 0, width_ = 0;
  std::vector<std::uint8_t> bits_;
};

// Unknown columns next to a free one (8-neighbours), sorted, once each.
std::vector<std::pair<long, long>> Frontier(const std::vector<std::pair<long, long>>& free,
                                            const FreeLookup& lookup) {
  std::vector<std::pair<long, long>> frontier;
  for (const auto& [i, j] : free) {
    for (long di = -1; di <= 1; ++di) {
      for (long dj = -1; dj <= 1; ++dj) {
        if (!lookup.Free(i + di, j + dj)) frontier.emplace_back(i + di, j + dj);
      }
    }
  }
  std::sort(frontier.begin(), frontier.end());
  frontier.erase(std::unique(frontier.begin(), frontier.end()), frontier.end());
  return frontier;
}

}  // namespace

std::vector<std::pair<long, long>> ObservedFreeMap::FrontierColumns() const {
  return Frontier(free_cells_, FreeLookup(free_cells_, free_));
}

Vec3 ObservedFreeMap::ColumnCentre(long i, long j, double h) const {
  return origin_ + (i + 0.5) * cell_ * e1_ + (j + 0.5) * cell_ * e2_ + (h - up_.dot(origin_)) * up_;
}

Segments ObservedFreeMap::FrontierWalls() const {
  // Walls on the edges an unknown frontier column shares with a free 4-neighbour (at both
  // corners and the midpoint of each such edge): regions then stop at the boundary between seen
  // and unseen columns, to within half the wall spacing, instead of reaching half a cell into
  // the unknown one. A column that touches seen space only diagonally keeps a wall at its
  // centre. Places are in doubled grid coordinates: (2i, 2j) is a corner, (2i+1, 2j+1) a centre.
  std::vector<std::pair<long, long>> places;  // sorted and made unique below
  auto edge = [&](long x0, long y0, long x1, long y1) {
    places.emplace_back(x0, y0);
    places.emplace_back((x0 + x1) / 2, (y0 + y1) / 2);
    places.emplace_back(x1, y1);
  };
  const FreeLookup lookup(free_cells_, free_);
  for (const auto& [i, j] : Frontier(free_cells_, lookup)) {
    const long x = 2 * i, y = 2 * j;
    bool side = false;
    if (lookup.Free(i - 1, j)) {
      edge(x, y, x, y + 2);
      side = true;
    }
    if (lookup.Free(i + 1, j)) {
      edge(x + 2, y, x + 2, y + 2);
      side = true;
    }
    if (lookup.Free(i, j - 1)) {
      edge(x, y, x + 2, y);
      side = true;
    }
    if (lookup.Free(i, j + 1)) {
      edge(x, y + 2, x + 2, y + 2);
      side = true;
    }
    if (!side) places.emplace_back(x + 1, y + 1);
  }
  std::sort(places.begin(), places.end());
  places.erase(std::unique(places.begin(), places.end()), places.end());
  Segments out;
  out.reserve(places.size());
  for (const auto& [X, Y] : places) {
    const Vec3 foot =
        origin_ + 0.5 * X * cell_ * e1_ + 0.5 * Y * cell_ * e2_ - up_.dot(origin_) * up_;
    out.push_back({foot + floor_ * up_, foot + ceiling_ * up_});
  }
  return out;
}

void ObservedFreeOptions::Validate() const {
  if (cell_size && !(*cell_size > 0.0 && std::isfinite(*cell_size))) {
    throw OptionError("observed_free.cell_size", std::to_string(*cell_size),
                      "cell_size > 0 and finite, or auto");
  }
  if (!(relative_depth_noise >= 0.0 && relative_depth_noise < 1.0)) {
    throw OptionError("observed_free.relative_depth_noise", std::to_string(relative_depth_noise),
                      "0 <= relative_depth_noise < 1");
  }
  if (!(noise_sigmas >= 0.0 && std::isfinite(noise_sigmas))) {
    throw OptionError("observed_free.noise_sigmas", std::to_string(noise_sigmas),
                      "noise_sigmas >= 0 and finite");
  }
  if (min_ray_stop && !(*min_ray_stop >= 0.0 && std::isfinite(*min_ray_stop))) {
    throw OptionError("observed_free.min_ray_stop", std::to_string(*min_ray_stop),
                      "min_ray_stop >= 0 and finite, or auto");
  }
  if (!(swept_radius >= 0.0 && std::isfinite(swept_radius))) {
    throw OptionError("observed_free.swept_radius", std::to_string(swept_radius),
                      "swept_radius >= 0 and finite");
  }
  if (!(field_of_view_deg > 0.0 && field_of_view_deg <= 180.0)) {
    throw OptionError("observed_free.field_of_view_deg", std::to_string(field_of_view_deg),
                      "0 < field_of_view_deg <= 180");
  }
  if (max_inferred_viewers < 1 || max_inferred_viewers > 64) {
    throw OptionError("observed_free.max_inferred_viewers", std::to_string(max_inferred_viewers),
                      "1 <= max_inferred_viewers <= 64");
  }
  if (viewer_spacing && !(*viewer_spacing > 0.0 && std::isfinite(*viewer_spacing))) {
    throw OptionError("observed_free.viewer_spacing", std::to_string(*viewer_spacing),
                      "viewer_spacing > 0 and finite, or auto");
  }
  if (!(max_blocked_share >= 0.0 && max_blocked_share <= 1.0)) {
    throw OptionError("observed_free.max_blocked_share", std::to_string(max_blocked_share),
                      "0 <= max_blocked_share <= 1");
  }
  if (min_points_per_column < 1 || min_points_per_column > 16) {
    throw OptionError("observed_free.min_points_per_column", std::to_string(min_points_per_column),
                      "1 <= min_points_per_column <= 16");
  }
  if (num_threads < 0 || num_threads > 1024) {
    throw OptionError("observed_free.num_threads", std::to_string(num_threads),
                      "0 <= num_threads <= 1024");
  }
  if (max_range && !(*max_range > 0.0 && std::isfinite(*max_range))) {
    throw OptionError("observed_free.max_range", std::to_string(*max_range),
                      "max_range > 0 and finite, or auto");
  }
}

void CheckObservations(const MapPoints& map, size_t num_poses) {
  const long long n_poses = static_cast<long long>(num_poses);
  const long long n_points = static_cast<long long>(map.points.size());
  for (size_t k = 0; k < map.observations.size(); ++k) {
    const Observation& o = map.observations[k];
    if (o.pose < 0 || o.pose >= n_poses) {
      throw InputError("observation " + std::to_string(k) + " names pose " +
                       std::to_string(o.pose) + ", but the trajectory has " +
                       std::to_string(n_poses) + " poses");
    }
    if (o.point < 0 || o.point >= n_points) {
      throw InputError("observation " + std::to_string(k) + " names point " +
                       std::to_string(o.point) + ", but the map has " + std::to_string(n_points) +
                       " points");
    }
  }
}

ObservedFreeOptions ResolveObservedFreeOptions(const ObservedFreeOptions& options,
                                               const MapScale& scale) {
  ObservedFreeOptions o = options;
  if (!o.cell_size) o.cell_size = 0.25 * scale.local;
  if (!o.min_ray_stop) o.min_ray_stop = *o.cell_size;
  if (!o.viewer_spacing) o.viewer_spacing = *o.cell_size;
  if (!o.max_range) o.max_range = 4.0 * scale.spread;
  return o;
}

ObservedFreeMap BuildObservedFree(const MapPoints& map, const std::vector<int>& kept,
                                  const Trajectory& trajectory, const VerticalEstimate& vertical,
                                  const MapScale& scale, const ObservedFreeOptions& options,
                                  ObservedFreeReport* report_out) {
  return internal::BuildObservedFree(map, kept, trajectory, vertical, scale, options, report_out,
                                     nullptr, nullptr);
}

namespace internal {

ObservedFreeMap BuildObservedFree(const MapPoints& map, const std::vector<int>& kept,
                                  const Trajectory& trajectory, const VerticalEstimate& vertical,
                                  const MapScale& scale, const ObservedFreeOptions& options,
                                  ObservedFreeReport* report_out, const CarveState* before,
                                  CarveState* after) {
  options.Validate();
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  CheckObservations(map, trajectory.size());
  ObservedFreeReport report;
  const ObservedFreeOptions resolved = ResolveObservedFreeOptions(options, scale);
  const double cell = *resolved.cell_size;
  const double min_stop = *resolved.min_ray_stop;
  const double max_range = *resolved.max_range;
  report.cell_size = cell;

  // The grid is anchored at the first pose, so it stays put as keyframes are appended.
  const Vec3 origin = trajectory.front().position;
  // Floor and ceiling over all tiles: frontier walls stand from the lowest floor to the highest
  // ceiling, so no region passes over or under them where the local heights differ.
  const double lowest_floor = vertical.LowestFloor(), highest_ceiling = vertical.HighestCeiling();
  ObservedFreeMap out(origin, vertical.up, cell, lowest_floor, highest_ceiling);

  // The carve frame: x, y across up, z along up, about `origin`.
  const Vec3 up = vertical.up.normalized();
  const Vec3 e1 = up.unitOrthogonal();
  const Vec3 e2 = up.cross(e1);
  auto local = [&](const Vec3& x) {
    const Vec3 d = x - origin;
    return Vec3(e1.dot(d), e2.dot(d), up.dot(d));
  };
  // Cells whose centre lies between the floor and the ceiling, by height index.
  auto height_index = [&](double v) {
    return static_cast<long long>(std::clamp(v, -2.0 * kMaxCellIndex, 2.0 * kMaxCellIndex));
  };
  const long long z_lo = height_index(std::ceil((lowest_floor - up.dot(origin)) / cell - 0.5));
  const long long z_hi = height_index(std::floor((highest_ceiling - up.dot(origin)) / cell - 0.5));
  std::vector<Cell> kept_cells;
  kept_cells.reserve(kept.size());
  for (int i : kept) {
    const Vec3 g = local(map.points[i]);
    if (WithinGrid(g, cell)) kept_cells.push_back(CellOf(g, cell));
  }
  const auto occupied_cells = std::make_shared<const OccupiedCells>(kept_cells);
  const OccupiedCells& occupied = *occupied_cells;

  // Viewers: as the input says, or inferred by geometry; grouped by point (stable, so each
  // point's rays come in the input's order).
  std::vector<Observation> inferred;
  Trajectory viewpoints;
  const std::vector<Observation>* observations = &map.observations;
  const Trajectory* cameras = &trajectory;
  if (map.observations.empty()) {
    std::vector<double> arc;
    viewpoints = Viewpoints(trajectory, *resolved.viewer_spacing, &arc);
    inferred = InferViewers(map.points, kept, viewpoints, arc, options, max_range, &report);
    observations = &inferred;
    cameras = &viewpoints;
  }
  std::vector<int> first(map.points.size() + 1, 0);  // CSR: the rays of point i
  for (const Observation& o : *observations) ++first[o.point + 1];
  for (size_t i = 0; i < map.points.size(); ++i) first[i + 1] += first[i];
  std::vector<int> viewer(observations->size());
  {
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (const Observation& o : *observations) viewer[fill[o.point]++] = o.pose;
  }

  // Viewing rays, stopped short of their points by the depth noise, per point in fixed chunks of
  // points (so the order columns are first marked in does not depend on the thread count). Where
  // viewers are inferred, a point whose rays are blocked more often than `max_blocked_share` lies
  // behind a surface, seen through a gap or a stretch without features: none of its rays is
  // trusted; and a column is seen free where trusted rays to at least `min_points_per_column`
  // different points, from two different viewpoints, cross it.
  // Observations the input gives are used as they are: each unblocked ray is trusted.
  const bool inferring = map.observations.empty();
  const size_t need = inferring ? static_cast<size_t>(options.min_points_per_column) : 1;
  const double max_blocked_share = inferring ? options.max_blocked_share : 1.0;
  const size_t n_kept = kept.size();

  // A live map's last carve: the kept points whose rays cannot have changed take its columns.
  using internal::CarveState;
  // Only the input's own observations: every ray of a point is traced and its clear rays all
  // mark (a share of 1 distrusts no point), which the invalidation below relies on.
  const bool keep = after != nullptr && !inferring && max_blocked_share >= 1.0;
  std::vector<char> reuse(n_kept, 0);
  if (keep && before != nullptr && before->valid && before->occupied && before->origin == origin &&
      before->up == vertical.up && before->cell == cell && before->min_stop == min_stop &&
      before->max_range == max_range && before->noise_sigmas == options.noise_sigmas &&
      before->relative_depth_noise == options.relative_depth_noise && before->z_lo == z_lo &&
      before->z_hi == z_hi) {
    // Poses that moved; cells that became occupied, by column (a bit per hashed column first).
    std::vector<char> moved(trajectory.size(), 0);
    for (size_t k = 0; k < std::min(trajectory.size(), before->cameras.size()); ++k) {
      moved[k] = trajectory[k].position != before->cameras[k];
    }
    // The point's entry in `before` where it was kept there at the same position, else null.
    auto stayed = [&](int point) -> const CarveState::Entry* {
      if (static_cast<size_t>(point) >= before->entry_of.size()) return nullptr;
      const int e = before->entry_of[point];
      if (e < 0) return nullptr;
      const CarveState::Entry& entry = before->entries[static_cast<size_t>(e)];
      return entry.x == map.points[point] ? &entry : nullptr;
    };
    // A cell can only have become occupied by a point kept now that was not, or has moved.
    std::vector<long long> new_columns;
    {
      for (const int point : kept) {
        if (stayed(point) != nullptr) continue;
        const Vec3 g = local(map.points[point]);
        if (!WithinGrid(g, cell)) continue;
        const Cell c = CellOf(g, cell);
        if (before->occupied->Contains(before->occupied->Start(c))) continue;
        new_columns.push_back(
            ObservedFreeMap::Key(static_cast<long>(c[0]), static_cast<long>(c[1])));
      }
      std::sort(new_columns.begin(), new_columns.end());
      new_columns.erase(std::unique(new_columns.begin(), new_columns.end()), new_columns.end());
    }
    constexpr std::uint64_t kFilterBits = 4096;
    std::vector<std::uint64_t> filter(kFilterBits / 64, 0);
    auto bit = [](long long column) {
      const std::uint64_t h = static_cast<std::uint64_t>(column) * 0x9E3779B97F4A7C15ULL;
      return (h >> 52) & (kFilterBits - 1);
    };
    for (const long long column : new_columns)
      filter[bit(column) / 64] |= 1ULL << (bit(column) % 64);
    auto crosses_new = [&](long long column) {
      const std::uint64_t b = bit(column);
      return ((filter[b / 64] >> (b % 64)) & 1ULL) != 0 &&
             std::binary_search(new_columns.begin(), new_columns.end(), column);
    };
    internal::ParallelFor(n_kept, internal::ResolveThreads(options.num_threads), [&](size_t k) {
      const int point = kept[k];
      const CarveState::Entry* was = stayed(point);
      if (was == nullptr) return;
      const CarveState::Entry& entry = *was;
      const int n_viewers = first[point + 1] - first[point];
      if (n_viewers != static_cast<int>(entry.viewers[1] - entry.viewers[0])) return;
      for (int v = 0; v < n_viewers; ++v) {
        const int pose = viewer[first[point] + v];
        if (pose != before->viewers[entry.viewers[0] + v]) return;
        if (static_cast<size_t>(pose) >= before->cameras.size() || moved[pose]) return;
      }
      for (std::uint32_t b = entry.blockers[0]; b < entry.blockers[1]; ++b) {
        if (!occupied.Contains(occupied.Start(before->blockers[b]))) return;
      }
      for (std::uint32_t m = entry.marks[0]; m < entry.marks[1]; ++m) {
        if (crosses_new(before->marks[m].column)) return;
      }
      for (std::uint32_t m = entry.outside[0]; m < entry.outside[1]; ++m) {
        if (crosses_new(before->outside[m])) return;
      }
      reuse[k] = 1;
    });
  }

  // Viewing rays, stopped short of their points by the depth noise, per point in fixed chunks of
  // points (so the order columns are first marked in does not depend on the thread count). Where
  // viewers are inferred, a point whose rays are blocked more often than `max_blocked_share` lies
  // behind a surface, seen through a gap or a stretch without features: none of its rays is
  // trusted; and a column is seen free where trusted rays to at least `min_points_per_column`
  // different points, from two different viewpoints, cross it.
  // Observations the input gives are used as they are: each unblocked ray is trusted.
  struct ChunkResult {
    // Each traced point's counts and columns, in kept order (points taken from `before` have
    // none here); `outside` and `blockers` only where the state is kept.
    struct Traced {
      int rays = 0, blocked = 0, too_short = 0;
      size_t marks_end = 0, outside_end = 0, blockers_end = 0;
    };
    std::vector<Traced> traced;
    std::vector<CarveState::Mark> marks;  // each point's columns once
    std::vector<long long> outside;
    std::vector<CarveState::Cell> blockers;
    int distrusted_points = 0, distrusted_rays = 0, skipped = 0;
  };
  constexpr size_t kChunk = 64;
  std::vector<ChunkResult> chunks((n_kept + kChunk - 1) / kChunk);
  internal::ParallelFor(
      chunks.size(), internal::ResolveThreads(options.num_threads), [&](size_t c) {
        ChunkResult& r = chunks[c];
        PointColumns columns;        // the point's unblocked rays' columns
        std::vector<long long> ray;  // one ray's columns between floor and ceiling
        for (size_t k = c * kChunk; k < std::min(n_kept, (c + 1) * kChunk); ++k) {
          if (reuse[k]) continue;
          const int point = kept[k];
          const Vec3& x = map.points[point];
          columns.Clear();
          const size_t outside_begin = r.outside.size();
          ChunkResult::Traced t;
          int cast = 0;
          for (int v = first[point]; v < first[point + 1]; ++v) {
            const Vec3& cam = (*cameras)[viewer[v]].position;
            const double depth = (x - cam).norm();
            if (depth > max_range) continue;
            const double stop =
                std::max(options.noise_sigmas * options.relative_depth_noise * depth, min_stop);
            ++t.rays;
            if (depth <= stop) {
              ++t.too_short;
              continue;
            }
            const Vec3 end = cam + (x - cam) * (1.0 - stop / depth);
            CarveState::Cell blocker;
            const RayResult traced =
                TraceRay(local(cam), local(end), cell, occupied, z_lo, z_hi, &ray,
                         keep ? &r.outside : nullptr, keep ? &blocker : nullptr);
            if (traced == RayResult::kNotCast) continue;
            ++cast;
            if (traced == RayResult::kBlocked) {
              ++t.blocked;
              if (keep) r.blockers.push_back(blocker);
              // Distrusted whatever the rays left to trace show: stop here.
              const int left = first[point + 1] - v - 1;
              if (t.blocked > max_blocked_share * (cast + left)) {
                r.skipped += left;
                break;
              }
              continue;
            }
            for (long long column : ray) columns.Add(column, viewer[v]);
          }
          if (keep) {  // the columns outside floor to ceiling once each
            std::sort(r.outside.begin() + static_cast<std::ptrdiff_t>(outside_begin),
                      r.outside.end());
            r.outside.erase(
                std::unique(r.outside.begin() + static_cast<std::ptrdiff_t>(outside_begin),
                            r.outside.end()),
                r.outside.end());
          }
          if (cast > 0 && t.blocked > max_blocked_share * cast) {
            ++r.distrusted_points;
            r.distrusted_rays += cast - t.blocked;
          } else {
            for (const PointColumns::Entry& e : columns.entries()) {
              r.marks.push_back({e.column, {e.viewers[0], e.viewers[1]}});
            }
          }
          t.marks_end = r.marks.size();
          t.outside_end = r.outside.size();
          t.blockers_end = r.blockers.size();
          r.traced.push_back(t);
        }
      });
  // Merged in kept order: a column is free once rays to `need` different points, from `need`
  // different viewpoints, crossed it (rays of one viewpoint to points in a line cross nothing).
  struct Support {
    int points = 0;
    int viewers[2] = {-1, -1};
    int n_viewers = 0;
    bool free = false;
  };
  std::unordered_map<long long, Support> support;
  size_t n_marks = 0;
  for (const ChunkResult& r : chunks) n_marks += r.marks.size();
  for (size_t k = 0; k < n_kept; ++k) {
    if (reuse[k]) {
      const CarveState::Entry& e = before->entries[before->entry_of[kept[k]]];
      n_marks += e.marks[1] - e.marks[0];
    }
  }
  if (need > 1) support.reserve(n_marks / 4 + 16);
  ColumnSet marked(need == 1 ? n_marks / 4 : 0);
  auto add_marks = [&](const CarveState::Mark* m, const CarveState::Mark* end) {
    if (need == 1) {  // every mark has a viewer: its column is free
      for (; m != end; ++m) {
        if (marked.Insert(m->column)) out.MarkFreeKey(m->column);
      }
      return;
    }
    for (; m != end; ++m) {
      Support& c = support[m->column];
      ++c.points;  // each point marks a column at most once: a count of different points
      for (int v : m->viewers) {
        if (v < 0 || c.n_viewers >= 2 || v == c.viewers[0]) continue;
        c.viewers[c.n_viewers++] = v;
      }
      if (!c.free && c.points >= static_cast<int>(need) &&
          c.n_viewers >= std::min<int>(2, static_cast<int>(need))) {
        c.free = true;
        out.MarkFreeKey(m->column);
      }
    }
  };
  CarveState next;
  if (keep) {
    next.valid = true;
    next.origin = origin;
    next.up = vertical.up;
    next.cell = cell;
    next.min_stop = min_stop;
    next.max_range = max_range;
    next.noise_sigmas = options.noise_sigmas;
    next.relative_depth_noise = options.relative_depth_noise;
    next.z_lo = z_lo;
    next.z_hi = z_hi;
    next.cameras.reserve(trajectory.size());
    for (const Pose& pose : trajectory) next.cameras.push_back(pose.position);
    next.occupied = occupied_cells;
    next.viewers.reserve(viewer.size());
    if (before != nullptr) {
      next.outside.reserve(before->outside.size() + 1024);
      next.blockers.reserve(before->blockers.size() + 1024);
    }
    next.entry_of.assign(map.points.size(), -1);
    next.entries.reserve(n_kept);
    next.marks.reserve(n_marks);
  }
  // Appends [from, end) to *to and sets range to where it went.
  auto append = [](auto* to, const auto* from, const auto* end, std::uint32_t range[2]) {
    range[0] = static_cast<std::uint32_t>(to->size());
    to->insert(to->end(), from, end);
    range[1] = static_cast<std::uint32_t>(to->size());
  };
  for (size_t c = 0; c < chunks.size(); ++c) {
    const ChunkResult& r = chunks[c];
    report.distrusted_points += r.distrusted_points;
    report.rays_distrusted += r.distrusted_rays;
    report.rays_skipped += r.skipped;
    size_t traced = 0;
    size_t marks = 0, outside = 0, blockers = 0;  // where the next traced point's begin
    for (size_t k = c * kChunk; k < std::min(n_kept, (c + 1) * kChunk); ++k) {
      const int point = kept[k];
      CarveState::Entry entry;
      entry.x = map.points[point];
      // The point's columns, outside columns and blockers: the last carve's, or traced now.
      const CarveState::Mark *marks_begin, *marks_end;
      const long long *outside_begin, *outside_end;
      const CarveState::Cell *blockers_begin, *blockers_end;
      if (reuse[k]) {
        const CarveState& b = *before;
        const CarveState::Entry& e = b.entries[b.entry_of[point]];
        entry.rays = e.rays;
        entry.blocked = e.blocked;
        entry.too_short = e.too_short;
        marks_begin = b.marks.data() + e.marks[0];
        marks_end = b.marks.data() + e.marks[1];
        outside_begin = b.outside.data() + e.outside[0];
        outside_end = b.outside.data() + e.outside[1];
        blockers_begin = b.blockers.data() + e.blockers[0];
        blockers_end = b.blockers.data() + e.blockers[1];
        ++next.reused;
      } else {
        const ChunkResult::Traced& t = r.traced[traced++];
        entry.rays = t.rays;
        entry.blocked = t.blocked;
        entry.too_short = t.too_short;
        marks_begin = r.marks.data() + marks;
        marks_end = r.marks.data() + t.marks_end;
        outside_begin = r.outside.data() + outside;
        outside_end = r.outside.data() + t.outside_end;
        blockers_begin = r.blockers.data() + blockers;
        blockers_end = r.blockers.data() + t.blockers_end;
        marks = t.marks_end;
        outside = t.outside_end;
        blockers = t.blockers_end;
        ++next.traced;
      }
      add_marks(marks_begin, marks_end);
      report.rays += entry.rays;
      report.rays_blocked += entry.blocked;
      report.rays_too_short += entry.too_short;
      if (keep) {
        append(&next.marks, marks_begin, marks_end, entry.marks);
        append(&next.outside, outside_begin, outside_end, entry.outside);
        append(&next.blockers, blockers_begin, blockers_end, entry.blockers);
        append(&next.viewers, viewer.data() + first[point], viewer.data() + first[point + 1],
               entry.viewers);
        next.entry_of[point] = static_cast<int>(next.entries.size());
        next.entries.push_back(entry);
      }
    }
  }
  // Offsets are 32 bits: a state past them (some 64 GiB of marks) is not kept.
  constexpr size_t kMaxOffset = std::numeric_limits<std::uint32_t>::max();
  if (std::max({next.viewers.size(), next.marks.size(), next.outside.size(),
                next.blockers.size()}) > kMaxOffset) {
    next = CarveState();
  }
  if (after != nullptr) *after = std::move(next);
  for (const auto& [column, c] : support) report.columns_unsupported += !c.free;

  // The robot's swept volume along its path.
  const Points path = internal::PathPositions(trajectory);
  const internal::PathSamples samples = internal::DensifyPath(path, 0.5 * cell);
  const long reach = static_cast<long>(std::ceil(options.swept_radius / cell));
  for (const Vec3& s : samples.points) {
    const auto [ci, cj] = out.ColumnOf(s);
    for (long di = -reach; di <= reach; ++di) {
      for (long dj = -reach; dj <= reach; ++dj) {
        const Vec3 centre = out.ColumnCentre(ci + di, cj + dj, up.dot(s));
        if ((di == 0 && dj == 0) || (centre - s).norm() <= options.swept_radius) {
          out.MarkFree(ci + di, cj + dj);
        }
      }
    }
  }

  report.free_columns = out.free_columns();
  report.frontier_columns = static_cast<int>(out.FrontierColumns().size());
  report.free_area = report.free_columns * cell * cell;
  if (!out.free_list().empty()) {
    long i0 = out.free_list()[0].first, i1 = i0, j0 = out.free_list()[0].second, j1 = j0;
    for (const auto& [i, j] : out.free_list()) {
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
    report.unknown_area =
        static_cast<double>((i1 - i0 + 1) * (j1 - j0 + 1)) * cell * cell - report.free_area;
  }
  if (report_out) *report_out = report;
  return out;
}

}  // namespace internal
}  // namespace navspace
