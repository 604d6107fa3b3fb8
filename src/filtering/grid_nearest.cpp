#include "filtering/grid_nearest_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/kdtree_internal.h"
#include "core/open_table_internal.h"
#include "core/parallel_internal.h"

namespace navspace::internal {
namespace {

// Cell coordinates are packed into a key, 21 bits an axis, each shifted by kShift so that the
// cells of a block around cell 0 (up to 4 cells out: the sample's widest) fit too; the cells of
// points are at most kMaxCellsPerAxis - 4 (the cell is held at least the widest extent over
// that), so no key reaches the top bit, and none is kEmpty.
constexpr int kBits = 21;
constexpr int64_t kShift = 8;
constexpr int64_t kMaxCellsPerAxis = (int64_t{1} << 20);

uint64_t Pack(int64_t ix, int64_t iy, int64_t iz) {
  return static_cast<uint64_t>(ix + kShift) | (static_cast<uint64_t>(iy + kShift) << kBits) |
         (static_cast<uint64_t>(iz + kShift) << (2 * kBits));
}
constexpr uint64_t kEmpty = ~uint64_t{0};
// Above the rounding of float squares that are subnormal (2^-150 each).
constexpr double kTiny = 1e-44;

// The cell's edge over the median width-th distance: a point whose width-th distance is the
// median's settles in its 27 cells wherever it lies in its own.
constexpr double kCellPerRadius = 1.5;
// A 27-cell block of more candidates is not scanned (its points try their 125-cell block,
// up to the second count), and what neither settles is left to the kd-tree, which is faster
// there (a search costs about what scanning 800 does: dense clumps of a noisy map).
constexpr size_t kMaxNearCandidates = 800;
constexpr size_t kMaxFarCandidates = 1500;

// The occupied cells by key: open addressing, linear probing.
class CellTable {
 public:
  void Reset(size_t expected) {
    const size_t capacity = OpenTableCapacity(expected, 16);
    keys_.assign(capacity, kEmpty);
    values_.resize(capacity);
    mask_ = capacity - 1;
  }
  // The value of `key`, given `value` first where it is new (*inserted then true).
  uint32_t FindOrInsert(uint64_t key, uint32_t value, bool* inserted) {
    for (size_t h = Hash(key) & mask_;; h = (h + 1) & mask_) {
      if (keys_[h] == key) {
        *inserted = false;
        return values_[h];
      }
      if (keys_[h] == kEmpty) {
        keys_[h] = key;
        values_[h] = value;
        *inserted = true;
        return value;
      }
    }
  }
  // The value of `key`, or -1 where no point is in that cell.
  int64_t Find(uint64_t key) const {
    for (size_t h = Hash(key) & mask_;; h = (h + 1) & mask_) {
      if (keys_[h] == key) return values_[h];
      if (keys_[h] == kEmpty) return -1;
    }
  }

 private:
  static uint64_t Hash(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return k;
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t mask_ = 0;
};

// The cloud binned into cells of edge `cell` from `lo` (in double, from the float coordinates):
// each occupied cell's coordinates and its points, contiguous.
struct Grid {
  std::array<double, 3> lo{};
  double cell = 0.0;
  CellTable table;
  std::vector<std::array<int64_t, 3>> coords;  // per occupied cell
  std::vector<uint32_t> start;                 // cell c's points: members[start[c], start[c + 1])
  std::vector<uint32_t> members;
  std::vector<uint32_t> cell_of;  // per point

  std::array<int64_t, 3> CellOf(const Eigen::Vector3f& p) const {
    const double inv = 1.0 / cell;
    std::array<int64_t, 3> c;
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int64_t>(std::floor((static_cast<double>(p[a]) - lo[a]) * inv));
    }
    return c;
  }
  // Bins the points; returns the number of occupied cells.
  size_t Bin(const std::vector<Eigen::Vector3f>& cloud) {
    const size_t n = cloud.size();
    table.Reset(n);
    coords.clear();
    cell_of.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const std::array<int64_t, 3> c = CellOf(cloud[i]);
      bool inserted = false;
      cell_of[i] = table.FindOrInsert(Pack(c[0], c[1], c[2]), static_cast<uint32_t>(coords.size()),
                                      &inserted);
      if (inserted) coords.push_back(c);
    }
    return coords.size();
  }
  void Fill() {
    const size_t m = coords.size();
    start.assign(m + 1, 0);
    for (const uint32_t c : cell_of) ++start[c + 1];
    for (size_t c = 0; c < m; ++c) start[c + 1] += start[c];
    members.resize(cell_of.size());
    std::vector<uint32_t> at(start.begin(), start.end() - 1);
    for (size_t i = 0; i < cell_of.size(); ++i)
      members[at[cell_of[i]]++] = static_cast<uint32_t>(i);
  }
};

// The cells of a block of (2 radius + 1)^3 around its centre, nearest first (by the sum of
// the offsets' magnitudes): the smallest values come early, so the first `width` give a tight
// first bound.
std::vector<std::array<int, 3>> BlockOrder(int radius) {
  std::vector<std::array<int, 3>> order;
  for (int ring = 0; ring <= 3 * radius; ++ring) {
    for (int dx = -radius; dx <= radius; ++dx)
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dz = -radius; dz <= radius; ++dz) {
          if (std::abs(dx) + std::abs(dy) + std::abs(dz) == ring) order.push_back({dx, dy, dz});
        }
  }
  return order;
}

// A thread's buffers: a block's candidates (side by side, for the loop over them to
// vectorise), their squared distances to the query, and the selection's.
struct Scratch {
  std::vector<float> x, y, z, d, kept, sorted, list;
  std::vector<unsigned> bucket;
  std::vector<double> radius;       // per point of the cell: its list's width-th distance
  std::vector<uint32_t> unsettled;  // positions in the cell
  void Reserve(size_t candidates) {
    for (std::vector<float>* v : {&x, &y, &z, &d, &kept}) v->resize(candidates);
    sorted.resize(candidates + 1);
    bucket.resize(candidates);
  }
};

// The occupied cells of the block of cell `at` (its cells in `order`) into *cells, in that
// order; returns their number of points.
size_t BlockCells(const Grid& grid, const std::array<int64_t, 3>& at,
                  const std::vector<std::array<int, 3>>& order, std::vector<int64_t>* cells) {
  cells->clear();
  size_t candidates = 0;
  for (const std::array<int, 3>& o : order) {
    const int64_t c = grid.table.Find(Pack(at[0] + o[0], at[1] + o[1], at[2] + o[2]));
    if (c < 0) continue;
    cells->push_back(c);
    candidates += grid.start[c + 1] - grid.start[c];
  }
  return candidates;
}

// The block of cell `at` of the given radius into s.x, s.y, s.z, nearest cells first; returns
// the number of candidates, or 0 where there are more than `max_candidates`.
size_t GatherBlock(const Grid& grid, const std::vector<Eigen::Vector3f>& cloud,
                   const std::array<int64_t, 3>& at, const std::vector<std::array<int, 3>>& order,
                   size_t max_candidates, Scratch* s) {
  thread_local std::vector<int64_t> cells;
  const size_t candidates = BlockCells(grid, at, order, &cells);
  if (candidates > max_candidates) return 0;
  s->Reserve(candidates);
  size_t m = 0;
  for (const int64_t c : cells) {
    for (uint32_t j = grid.start[c]; j < grid.start[c + 1]; ++j) {
      const Eigen::Vector3f& p = cloud[grid.members[j]];
      s->x[m] = p.x();
      s->y[m] = p.y();
      s->z[m] = p.z();
      ++m;
    }
  }
  return m;
}

// The squared distances from q to the m candidates into s->d, in the tree's arithmetic
// (TreeSquaredDistance: query minus point, the squares summed x, y, z).
void Distances(const Eigen::Vector3f& q, size_t m, Scratch* s) {
  const float qx = q.x(), qy = q.y(), qz = q.z();
  const float *x = s->x.data(), *y = s->y.data(), *z = s->z.data();
  float* d = s->d.data();
  for (size_t j = 0; j < m; ++j) {
    float r = 0.0f;
    const float dx = qx - x[j];
    r += dx * dx;
    const float dy = qy - y[j];
    r += dy * dy;
    const float dz = qz - z[j];
    r += dz * dz;
    d[j] = r;
  }
}

// The width smallest of s->d[0, m), ascending, into s->list, given `bound`, at least the
// width-th smallest. Those up to the bound are gathered without a branch and sorted by bucket
// of the squared distance (32 to the bound: on a surface each holds about as many), only the
// buckets up to the one where the count reaches width; then an insertion sort, which moves
// each value within its bucket only. The bucket grows with the value, so the width smallest
// lie in those buckets. (Sorting them into a list one by one cost twice as much: every
// insertion a mispredicted branch and a shift.)
void SelectSmallest(size_t m, float bound, size_t width, Scratch* s) {
  const float* d = s->d.data();
  float* v = s->kept.data();
  size_t below = 0;
  for (size_t j = 0; j < m; ++j) {
    v[below] = d[j];
    below += static_cast<size_t>(d[j] <= bound);
  }
  s->list.resize(width);
  if (!(bound > 0.0f)) {  // width zeros (points repeated): the bound is the width-th smallest
    std::fill(s->list.begin(), s->list.end(), 0.0f);
    return;
  }
  if (!(bound >= 1e-30f && bound <= 1e30f)) {
    // Buckets of the bound would overflow (squares near float's ends: overflowed to infinity,
    // or subnormal): sorted plainly.
    std::partial_sort(v, v + width, v + below);
    std::copy(v, v + width, s->list.begin());
    return;
  }
  constexpr unsigned kBuckets = 32;
  unsigned count[kBuckets] = {};
  const float scale = static_cast<float>(kBuckets) / bound;
  unsigned* bucket = s->bucket.data();
  for (size_t j = 0; j < below; ++j) {
    bucket[j] = std::min(static_cast<unsigned>(v[j] * scale), kBuckets - 1);
  }
  for (size_t j = 0; j < below; ++j) ++count[bucket[j]];
  unsigned last = 0;
  size_t total = 0;
  for (; last + 1 < kBuckets; ++last) {
    total += count[last];
    if (total >= width) break;
  }
  if (total < width) total += count[last];  // the last bucket (reached only if the bound is loose)
  // Each kept bucket's next slot; the values beyond share one slot past the end.
  unsigned offset[kBuckets + 1];
  unsigned at = 0;
  for (unsigned k = 0; k <= last; ++k) {
    offset[k] = at;
    at += count[k];
  }
  for (unsigned k = last + 1; k <= kBuckets; ++k) offset[k] = at;
  float* out = s->sorted.data();
  for (size_t j = 0; j < below; ++j) {
    const unsigned k = std::min(bucket[j], last + 1);
    out[offset[k]] = v[j];
    offset[k] += static_cast<unsigned>(k <= last);
  }
  for (size_t j = 1; j < total; ++j) {
    const float value = out[j];
    size_t t = j;
    for (; t > 0 && out[t - 1] > value; --t) out[t] = out[t - 1];
    out[t] = value;
  }
  std::copy(out, out + width, s->list.begin());
}

// The smallest distance from q to the outside of the block of `radius` around cell `at`, less
// far more than the rounding of a point's cell (a point outside the block is beyond one of its
// faces: a coordinate at least this far from q's).
double GapToOutside(const Grid& grid, const Eigen::Vector3f& q, const std::array<int64_t, 3>& at,
                    int radius) {
  double gap = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double low = grid.lo[a] + static_cast<double>(at[a] - radius) * grid.cell;
    const double high = grid.lo[a] + static_cast<double>(at[a] + radius + 1) * grid.cell;
    const double x = static_cast<double>(q[a]);
    gap = std::min({gap, x - low, high - x});
  }
  return gap - 1e-6 * grid.cell;
}

// A bound on the distance of a float squared distance `squared` (above its roundings, relative
// and, where subnormal, absolute).
double RadiusAbove(float squared) {
  return std::sqrt(static_cast<double>(squared) * (1.0 + 1e-6) + kTiny);
}

// A float bound on every float squared distance of points within `radius` (above the roundings
// of their squares and of the cast).
float SquaredAbove(double radius) {
  return static_cast<float>(radius * radius * (1.0 + 1e-5) + kTiny);
}

// Whether a list whose width-th value is `worst` holds the cloud's width smallest: every point
// outside has a coordinate at least `gap` away, so in float its squared distance is at least
// gap^2 less a few roundings of 2^-24 each (relative; absolute, 2^-150 each, where the squares
// are subnormal), no smaller than `worst`.
bool Settles(float worst, double gap) {
  return gap > 0.0 && static_cast<double>(worst) <= gap * gap * (1.0 - 1e-6) - kTiny;
}

}  // namespace

GridNearestReport GridNearest(const std::vector<Eigen::Vector3f>& cloud, size_t width,
                              int num_threads, float* nearest, std::vector<char>* settled) {
  GridNearestReport report;
  const size_t n = cloud.size();
  // (A list wider than a 27-cell block may hold would come from 125-cell blocks alone, capped
  // not far above: left to the kd-tree.)
  if (n < 2 * width || width == 0 || width > kMaxNearCandidates) {
    report.left = n;
    return report;
  }
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const Eigen::Vector3f& p : cloud) {
    if (!p.allFinite()) {  // no cell for it: every point to the kd-tree
      report.left = n;
      return report;
    }
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<double>(p[a]));
      hi[a] = std::max(hi[a], static_cast<double>(p[a]));
    }
  }
  double widest = 0.0;
  for (int a = 0; a < 3; ++a) widest = std::max(widest, hi[a] - lo[a]);
  if (!(widest > 0.0) || !std::isfinite(widest)) {
    report.left = n;
    return report;
  }
  // Cells of about `target` points each where occupied: from the box's volume (right for points
  // filling it), then scaled by the occupancy found (points on surfaces fill few cells).
  const double target = std::max(2.0, static_cast<double>(width) / 4.0);
  const double smallest = widest / static_cast<double>(kMaxCellsPerAxis - 4);
  double volume = 1.0;
  for (int a = 0; a < 3; ++a) volume *= std::max(hi[a] - lo[a], 1e-3 * widest);
  Grid grid;
  grid.lo = lo;
  grid.cell = std::max(smallest, std::cbrt(volume * target / static_cast<double>(n)));
  for (int pass = 0;; ++pass) {
    const double occupancy = static_cast<double>(n) / static_cast<double>(grid.Bin(cloud));
    if (pass == 3 || (occupancy > target / 1.5 && occupancy < target * 1.5)) break;
    const double scale = std::clamp(std::pow(target / occupancy, 0.4), 0.25, 4.0);
    grid.cell = std::max(smallest, grid.cell * scale);
  }
  grid.Fill();
  static const std::array<std::vector<std::array<int, 3>>, 5> kOrders = {
      {{}, BlockOrder(1), BlockOrder(2), BlockOrder(3), BlockOrder(4)}};
  const std::vector<std::array<int, 3>>&kNear = kOrders[1], &kFar = kOrders[2];
  constexpr size_t kSample = 32;
  // Clumped maps (a street's facades) fill few cells densely: the cell is halved while the
  // median sample point's 27 cells hold more than 32 width points (the sample's scans below
  // would cost more than the pass).
  for (int halving = 0; halving < 4; ++halving) {
    std::vector<size_t> counts;
    std::vector<int64_t> cells;
    for (size_t j = 0; j < kSample; ++j) {
      counts.push_back(BlockCells(grid, grid.coords[grid.cell_of[j * n / kSample]], kNear, &cells));
    }
    std::nth_element(counts.begin(), counts.begin() + kSample / 2, counts.end());
    if (counts[kSample / 2] <= 32 * width || grid.cell / 2 < smallest) break;
    grid.cell /= 2;
    grid.Bin(cloud);
    grid.Fill();
  }
  // Then the cell from the points' own width-th distances: their median over a sample, each
  // found exactly from blocks growing until settled. A point settles in its 27 cells where its
  // width-th distance is below its distance to their outside (one to one and a half cells).
  {
    thread_local Scratch s;
    std::vector<double> radii;
    for (size_t j = 0; j < kSample; ++j) {
      const size_t i = j * n / kSample;
      const std::array<int64_t, 3> at = grid.coords[grid.cell_of[i]];
      for (int radius = 1; radius <= 4; ++radius) {
        const size_t m = GatherBlock(grid, cloud, at, kOrders[radius], 64 * width, &s);
        if (m == 0) break;  // beyond the cap; wider blocks hold more still
        if (m < width) continue;
        Distances(cloud[i], m, &s);
        std::nth_element(s.d.begin(), s.d.begin() + static_cast<long>(width - 1),
                         s.d.begin() + static_cast<long>(m));
        const float worst = s.d[width - 1];
        if (Settles(worst, GapToOutside(grid, cloud[i], at, radius))) {
          radii.push_back(std::sqrt(static_cast<double>(worst)));
          break;
        }
      }
    }
    if (radii.size() >= kSample / 2) {
      std::nth_element(radii.begin(), radii.begin() + static_cast<long>(radii.size() / 2),
                       radii.end());
      grid.cell = std::max(smallest, kCellPerRadius * radii[radii.size() / 2]);
      grid.Bin(cloud);
      grid.Fill();
    }
  }
  report.cell = grid.cell;

  const size_t cells = grid.coords.size();
  constexpr size_t kChunk = 64;
  ParallelFor((cells + kChunk - 1) / kChunk, num_threads, [&](size_t chunk) {
    thread_local Scratch s;
    // Point i's list s.list, kept where no point outside the block of `radius` can be nearer.
    auto settle = [&](uint32_t i, const std::array<int64_t, 3>& at, int radius) {
      if (!Settles(s.list[width - 1], GapToOutside(grid, cloud[i], at, radius))) return false;
      std::copy(s.list.begin(), s.list.end(), nearest + static_cast<size_t>(i) * width);
      (*settled)[i] = 1;
      return true;
    };
    const size_t end = std::min(cells, (chunk + 1) * kChunk);
    for (size_t c = chunk * kChunk; c < end; ++c) {
      const std::array<int64_t, 3>& at = grid.coords[c];
      const uint32_t first = grid.start[c], size = grid.start[c + 1] - first;
      s.radius.assign(size, std::numeric_limits<double>::infinity());
      s.unsettled.clear();
      // The 27 cells around: each point's list, settled where the block's outside is no nearer.
      const size_t m = GatherBlock(grid, cloud, at, kNear, kMaxNearCandidates, &s);
      if (m < width) {
        for (uint32_t e = 0; e < size; ++e) s.unsettled.push_back(e);
      }
      for (uint32_t e = 0; m >= width && e < size; ++e) {
        const uint32_t i = grid.members[first + e];
        Distances(cloud[i], m, &s);
        // A bound on the width-th smallest: the largest of the first width (the nearest
        // cells'), or through an earlier point p of the cell, which shares the block: the
        // points of its list lie within |q - p| plus its width-th distance of q (raised past
        // the roundings of the float distances).
        // The cell's points are the block's first candidates, so s.d[f] is q's squared
        // distance to its f-th; the last 8 are tried (a cell of a dense map holds hundreds).
        float bound = *std::max_element(s.d.begin(), s.d.begin() + static_cast<long>(width));
        for (uint32_t f = e > 8 ? e - 8 : 0; f < e; ++f) {
          bound = std::min(bound, SquaredAbove(s.radius[f] + RadiusAbove(s.d[f])));
        }
        SelectSmallest(m, bound, width, &s);
        s.radius[e] = RadiusAbove(s.list[width - 1]);
        if (!settle(i, at, 1)) s.unsettled.push_back(e);
      }
      if (s.unsettled.empty()) continue;
      // The 125 cells around for the others (their 27 cells' width-th value bounds the search).
      const size_t far = GatherBlock(grid, cloud, at, kFar, kMaxFarCandidates, &s);
      if (far < width) continue;
      for (const uint32_t e : s.unsettled) {
        const uint32_t i = grid.members[first + e];
        Distances(cloud[i], far, &s);
        float bound = *std::max_element(s.d.begin(), s.d.begin() + static_cast<long>(width));
        if (std::isfinite(s.radius[e])) bound = std::min(bound, SquaredAbove(s.radius[e]));
        SelectSmallest(far, bound, width, &s);
        settle(i, at, 2);
      }
    }
  });
  for (size_t i = 0; i < n; ++i) report.settled += static_cast<size_t>((*settled)[i] != 0);
  report.left = n - report.settled;
  return report;
}

}  // namespace navspace::internal
