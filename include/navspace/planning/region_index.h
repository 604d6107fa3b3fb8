#pragma once
/// @file
/// Point and segment queries on the union of a map's regions, for planning.
///
/// The regions are eroded by the robot's radius r: with unit face normals, {x | A x <= b - r}
/// is exactly the set of centres of balls of radius r inside {x | A x <= b} (Minkowski erosion of
/// a polytope by a ball), so a sphere robot becomes a point. The certificate carries over: a kept
/// point p has a face with a . p - b >= margin, a state x in the eroded region has a . x <= b - r,
/// so |p - x| >= margin + r.
///
/// The index is a uniform grid over the union's bounding box. Each cell lists the regions that
/// can meet it (a vertex box overlaps the cell and no face has all eight corners beyond it),
/// deepest at the cell centre first, each with only the faces whose planes cross the cell (the
/// others hold the whole cell), and the region that holds the whole cell where there is one
/// (convexity: holding its eight corners): inside such a cell a query costs one array read.
/// All queries are const and thread safe.

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/geometry/polytope.h"

namespace navspace {

struct RegionIndexOptions {
  /// Radius of the robot (a sphere about the state's position), map units, >= 0. The regions
  /// are eroded by it.
  double robot_radius = 0.0;
  /// Grid cell, map units. nullopt: auto, a sixth of the median smallest side of the regions'
  /// boxes rounded down to a power of 2^(1/4) (so that it stays put while a live map
  /// changes), coarsened by 1.25 until the grid has at most `max_cells` cells. The grid is
  /// anchored at multiples of the cell, which can leave 2 cells an axis however coarse: it has
  /// at most max(max_cells, 8).
  std::optional<double> cell_size;
  /// Upper bound on the number of grid cells, [1, 2^26].
  long max_cells = 1L << 21;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

/// Part [0, t] of a segment p + s (q - p), s in [0, 1], that lies in the union.
struct SegmentCover {
  /// False if p itself lies outside every region (t is then 0).
  bool start_inside = false;
  /// Largest t with the whole of [0, t] inside the union (stepped back by rounding where the cut
  /// lies on a face plane, so that the point at t itself answers Contains()). 1 iff the whole
  /// segment is inside.
  double t = 0.0;
  bool whole() const { return start_inside && t >= 1.0; }
};

struct NearestRegion {
  /// -1 if there are no regions.
  int region = -1;
  /// Euclidean distance from the query to the (eroded) region, 0 inside.
  double distance = 0.0;
};

class RegionIndex {
 private:
  // Per cell c: entries [cell_begin_[c], cell_begin_[c + 1]); entry e tests the planes
  // plane_ids_[entries_[e].plane_begin, entries_[e + 1].plane_begin) of its region (none: the
  // region holds the cell), stored row by row from region_plane_begin_[region].
  struct CellEntry {
    int region;
    int plane_begin;
  };
  struct Plane {
    double a0, a1, a2, b;
  };

 public:
  /// @throws OptionError on invalid options. A region left without interior by the erosion is
  /// skipped (see num_usable()), not an error.
  explicit RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options = {});
  /// The same index, taking over from `previous` (an index of an earlier step of an incremental
  /// build, with the same robot radius) the per-region work (the interior check, the box, and
  /// where the cell size is the same the region's grid cells) of every region whose polytope is
  /// one of previous's at the same index or up to 8 away: equal to the index built without it.
  RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options,
              const RegionIndex& previous);

  int size() const { return static_cast<int>(eroded_.size()); }
  /// Regions that keep a non-empty interior after erosion.
  int num_usable() const { return num_usable_; }
  double robot_radius() const { return radius_; }
  double cell_size() const { return cell_; }
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  /// Region i eroded by the robot radius.
  const Polytope& eroded(int i) const { return eroded_[i]; }

  /// The queries below never throw: they run inside planners' inner loops. A non-finite point
  /// (or segment end) is in no region: Find -1, Contains and SegmentInside false, Clearance
  /// -inf, Nearest region -1 at infinite distance, Cover covering nothing.
  ///
  /// A region whose eroded polytope holds x (the deepest-ranked one found first), or -1.
  int Find(const Vec3& x) const;
  bool Contains(const Vec3& x) const { return Find(x) >= 0; }

  /// A certified lower bound on the clearance of x: inside, the largest depth of x in a region
  /// holding it (the ball of that radius lies in that region, so in the union); outside, minus a
  /// lower bound on the distance from x to the union; -inf for a non-finite x.
  double Clearance(const Vec3& x) const;

  /// Exact cover of a straight segment: walking the grid cells the segment crosses, each listed
  /// region clips the cell's portion by the few planes that cross the cell (its other faces hold
  /// the whole cell) to one exact interval, and the covered prefix grows through them. No
  /// resolution is involved.
  SegmentCover Cover(const Vec3& p, const Vec3& q) const;
  /// True iff the whole segment lies in the union.
  bool SegmentInside(const Vec3& p, const Vec3& q) const;

  /// The region nearest to x and the exact distance (0 if x is inside one; region -1 and an
  /// infinite distance for a non-finite x or without usable regions).
  NearestRegion Nearest(const Vec3& x) const;

  /// Heap bytes of the grid (cells, entries, planes).
  size_t grid_bytes() const {
    return cell_begin_.size() * sizeof(int) + entries_.size() * sizeof(CellEntry) +
           plane_ids_.size() * sizeof(std::uint16_t) + planes_.size() * sizeof(Plane) +
           region_plane_begin_.size() * sizeof(int);
  }
  /// Grid cells, and (region, cell) entries over all of them; 0 without usable regions.
  long num_cells() const { return std::max(0L, static_cast<long>(cell_begin_.size()) - 1); }
  long num_entries() const { return std::max(0L, static_cast<long>(entries_.size()) - 1); }

  /// Regions whose cells this index took over from the previous one it was given (the same
  /// eroded polytope and cell size), not rasterised again.
  int num_reused() const { return num_reused_; }

  /// Regions a cell lists for x (empty outside the grid); for tests and diagnostics.
  std::vector<int> Candidates(const Vec3& x) const;

 private:
  RegionIndex(const std::vector<Region>& regions, const RegionIndexOptions& options,
              const RegionIndex* previous);
  bool CellsOf(const Vec3& x, long c[3]) const;  // per axis; false outside the grid
  long CellOf(const Vec3& x) const;              // -1 outside the grid
  // The raw end of the covered prefix (no rounding step-back); *start_inside false if p is out.
  double Reach(const Vec3& p, const Vec3& q, bool* start_inside) const;
  // x (in entry e's cell) against the planes of e's region that cross the cell; the region's
  // other faces hold the whole cell.
  bool InsideEntry(int e, const Vec3& x) const;

  // One region's cells, in absolute grid coordinates (floor(x / cell) per axis), each with the
  // faces whose planes cross it and the depth of its centre: kept, so that an index of a later
  // step with the same cell size takes an unchanged region's cells over.
  struct RasterEntry {
    long long x, y, z;
    double depth;
    int face_begin, face_count;  // into `faces`
  };
  struct Raster {
    std::vector<RasterEntry> entries;
    std::vector<std::uint16_t> faces;
  };

  std::vector<Polytope> eroded_;
  std::vector<char> usable_;
  std::vector<Eigen::AlignedBox3d> boxes_;  // each usable region's vertex box
  int num_usable_ = 0;
  int num_reused_ = 0;
  double radius_ = 0.0;
  double cell_ = 1.0;
  Eigen::AlignedBox3d bounds_;
  long long origin_[3] = {0, 0, 0};  // the grid's first cell, in absolute grid coordinates
  Eigen::Array3i dims_ = Eigen::Array3i::Zero();
  std::vector<std::shared_ptr<const Raster>> rasters_;  // per region; null where not usable
  std::vector<int> cell_begin_;
  std::vector<CellEntry> entries_;
  std::vector<std::uint16_t> plane_ids_;
  std::vector<Plane> planes_;  // every usable region's faces, row by row
  std::vector<int> region_plane_begin_;
};

/// Euclidean distance from x to the polytope P (0 inside), by Dykstra's alternating projections
/// onto its faces' half-spaces; accurate to about 1e-9 of the distance for the small polytopes
/// here. @pre P is not empty.
double DistanceToPolytope(const Polytope& P, const Vec3& x);

}  // namespace navspace
