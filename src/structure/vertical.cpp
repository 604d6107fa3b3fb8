// The only translation unit that instantiates PCL's sample consensus: from PCL's template
// sources (PCL_NO_PRECOMPILE), not libpcl_sample_consensus, whose 14 MB of bound-now symbols took
// 6 ms of every start of navspace to load for the two models used here.
#define PCL_NO_PRECOMPILE
#include "navspace/core/primitives.h"
#include "navspace/structure/vertical.h"

#include "core/format_internal.h"

// PCL's console messages compiled out of this translation unit, the only one of the library
// that includes PCL: RANSAC reports the degenerate samples the fit expects (and handles) through
// them, and they were all the library took from libpcl_common, which then loaded (with libgomp)
// at every start of navspace, 0.7 ms. Nor does the library set PCL's verbosity, a global of
// the program it is part of. print.h first, so that the headers below use these definitions.
#include <pcl/console/print.h>
#undef PCL_LOG_STREAM
#undef PCL_ALWAYS
#undef PCL_ERROR
#undef PCL_WARN
#undef PCL_INFO
#undef PCL_DEBUG
#undef PCL_VERBOSE
#define PCL_LOG_STREAM(LEVEL, STREAM, CSTR, ATTR, FG, ARGS) static_cast<void>(0)
#define PCL_ALWAYS(...) static_cast<void>(0)
#define PCL_ERROR(...) static_cast<void>(0)
#define PCL_WARN(...) static_cast<void>(0)
#define PCL_INFO(...) static_cast<void>(0)
#define PCL_DEBUG(...) static_cast<void>(0)
#define PCL_VERBOSE(...) static_cast<void>(0)

#include <pcl/common/centroid.h>
#include <pcl/common/common.h>
#include <pcl/common/concatenate.h>
#include <pcl/common/eigen.h>
#include <pcl/memory.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/search.h>
#include <pcl/types.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_01.hpp>
#include <boost/random/uniform_int.hpp>
#include <boost/random/variate_generator.hpp>

#include <ctime>
#include <memory>
#include <set>
// Hidden: navspace's instances of the sample consensus templates stay its own. Exported, they
// would be interposed by libpcl_sample_consensus's (compiled with other flags) in a program that
// loads that library first (the dense commands), and the floor and ceiling could differ by build.
// What those headers include from elsewhere (PCL's common and search, boost, the C++ library)
// comes first, above, so that it keeps its own visibility.
#pragma GCC visibility push(hidden)
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/sac.h>
#include <pcl/sample_consensus/sac_model.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#pragma GCC visibility pop

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>
#include <vector>
#include <limits>

#include "core/pcl_cloud_internal.h"
#include "navspace/core/error.h"

namespace navspace {
namespace {

// The auto plane tolerance over MapScale::spread (ResolveVerticalOptions, and EstimateUp's
// dominant plane where no tolerance is given).
constexpr double kPlaneTolerancePerSpread = 0.1;

struct Plane {
  bool found = false;
  double height = 0.0;
  int support = 0;
};

// The outermost points of `pts` along `dir` per column of a grid perpendicular to it (cell
// `cell`): the points a floor (dir = -up) or a ceiling (dir = +up) would be made of. Walls end
// at the floor and ceiling, so their columns agree. The second outermost point stands for a
// column of three or more, so a lone outlier beyond the surface does not.
Points ColumnExtremes(const Points& pts, const Vec3& dir, double cell) {
  const Vec3 e1 = dir.unitOrthogonal();
  const Vec3 e2 = dir.cross(e1);
  struct Top2 {
    double h1 = -std::numeric_limits<double>::infinity(), h2 = h1;
    int i1 = -1, i2 = -1, n = 0;
  };
  std::map<std::pair<long long, long long>, Top2> columns;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    const auto key = std::make_pair(static_cast<long long>(std::floor(e1.dot(pts[i]) / cell)),
                                    static_cast<long long>(std::floor(e2.dot(pts[i]) / cell)));
    Top2& c = columns[key];
    const double h = dir.dot(pts[i]);
    ++c.n;
    if (h > c.h1) {
      c.h2 = c.h1;
      c.i2 = c.i1;
      c.h1 = h;
      c.i1 = i;
    } else if (h > c.h2) {
      c.h2 = h;
      c.i2 = i;
    }
  }
  Points out;
  out.reserve(columns.size());
  for (const auto& [key, c] : columns) out.push_back(pts[c.n >= 3 ? c.i2 : c.i1]);
  return out;
}

// The dominant plane perpendicular to `up` among `pts` (heights relative to `origin`).
Plane FitPerpendicularPlane(const Points& pts, const Vec3& up, const Vec3& origin, double tolerance,
                            double max_tilt_rad, int min_support) {
  Plane plane;
  if (static_cast<int>(pts.size()) < std::max(3, min_support)) return plane;
  // In units of the tolerance: PCL's sample checks use absolute thresholds, so a map in other
  // units would otherwise find other planes (or none).
  const auto cloud = internal::ToPclCloud(pts, origin, 1.0 / tolerance);
  // Deterministic: PCL seeds its sampler with a fixed value unless asked for a random one.
  auto model = pcl::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(cloud);
  model->setAxis(up.cast<float>());
  model->setEpsAngle(max_tilt_rad);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model);
  ransac.setDistanceThreshold(1.0);
  ransac.setMaxIterations(500);
  if (!ransac.computeModel()) return plane;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  if (static_cast<int>(inliers.size()) < min_support) return plane;
  std::vector<double> h;
  h.reserve(inliers.size());
  for (int i : inliers) h.push_back(up.dot(pts[i] - origin));
  // The median of the inliers, then moved to their densest band: columns of wall points that
  // end short of the surface lie within the tolerance too, all on one side, and would pull a
  // plain median towards the inside.
  auto median_within = [&](double centre, double half_width) {
    std::vector<double> near;
    for (double x : h) {
      if (std::abs(x - centre) <= half_width) near.push_back(x);
    }
    return Median(std::move(near), centre);
  };
  double height = median_within(0.0, std::numeric_limits<double>::infinity());
  for (int round = 0; round < 4; ++round) height = median_within(height, 0.5 * tolerance);
  plane.found = true;
  plane.height = height + up.dot(origin);
  plane.support = static_cast<int>(inliers.size());
  return plane;
}

// The normal of the plane that most points lie on, where at least a fifth of them do.
std::optional<Vec3> DominantPlaneNormal(const Points& pts, const Vec3& origin, double tolerance) {
  if (pts.size() < 20) return std::nullopt;
  const auto cloud = internal::ToPclCloud(pts, origin, 1.0 / tolerance);  // as above
  auto model = pcl::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(cloud);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model);
  ransac.setDistanceThreshold(1.0);
  ransac.setMaxIterations(500);
  if (!ransac.computeModel()) return std::nullopt;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  if (inliers.size() * 5 < pts.size()) return std::nullopt;
  Eigen::VectorXf coeff;
  ransac.getModelCoefficients(coeff);
  const Vec3 n(coeff(0), coeff(1), coeff(2));
  if (!(n.norm() > 0.0)) return std::nullopt;
  return Vec3(n.normalized());
}

// A point of the map on the dominant plane's side: the median point along the normal.
Vec3 MedianPointAlong(const Points& pts, const Vec3& n) {
  std::vector<std::pair<double, int>> h;
  h.reserve(pts.size());
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) h.emplace_back(n.dot(pts[i]), i);
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return pts[h[h.size() / 2].second];
}

// A tile's own height from its column extremes (height along the surface's outward direction:
// the ceiling's, or the floor's negated; and plane coordinates), or nothing where it keeps
// `global`: the densest band of the extremes more than two tolerances beyond global, or of those
// more than two inside it (see the header), with the rectangle its columns span.
struct Extreme {
  double h;
  Eigen::Vector2d q;
  bool operator<(const Extreme& o) const { return h < o.h; }
};
struct Band {
  double height = 0.0;
  int support = 0;
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  // its extent
};
// The densest band `width` wide among the sorted extremes with heights in [lo, hi], at its lower
// quartile (a tile's surface errs inwards: its points carry the depth noise of a far view).
std::optional<Band> DensestBand(const std::vector<Extreme>& sorted, double lo, double hi,
                                double width) {
  std::optional<Band> best;
  size_t best_a = 0;
  const auto first =
      std::lower_bound(sorted.begin(), sorted.end(), Extreme{lo, Eigen::Vector2d::Zero()});
  const auto last =
      std::upper_bound(sorted.begin(), sorted.end(), Extreme{hi, Eigen::Vector2d::Zero()});
  for (auto a = first, b = first; a != last; ++a) {
    while (b != last && b->h - a->h <= width) ++b;
    const int n = static_cast<int>(b - a);
    if (!best || n > best->support) {
      best = Band{(a + n / 4)->h, n};
      best_a = static_cast<size_t>(a - sorted.begin());
    }
  }
  if (best) {
    best->min = best->max = sorted[best_a].q;
    for (size_t k = best_a; k < best_a + static_cast<size_t>(best->support); ++k) {
      best->min = best->min.cwiseMin(sorted[k].q);
      best->max = best->max.cwiseMax(sorted[k].q);
    }
  }
  return best;
}

std::optional<Band> LocalBand(std::vector<Extreme> h, double global, double tolerance,
                              int min_support) {
  std::sort(h.begin(), h.end());
  const int n = static_cast<int>(h.size());
  const int need = std::max(min_support, (n + 4) / 5);
  const double inf = std::numeric_limits<double>::infinity();
  int near = 0;
  for (const Extreme& x : h) near += std::abs(x.h - global) <= 2.0 * tolerance;
  auto count_beyond = [&](double level) {
    return h.end() - std::upper_bound(h.begin(), h.end(), Extreme{level, {}});
  };
  // Bands three tolerances wide: a hall's surfaces are seen from afar, with depth noise.
  const double width = 3.0 * tolerance;
  if (const auto up = DensestBand(h, global + 2.0 * tolerance, inf, width)) {
    if (up->support >= need && up->support > near &&
        count_beyond(up->height + width + 2.0 * tolerance) <= 2) {
      return up;
    }
  }
  if (near >= 3) return std::nullopt;
  // Inside the global height, a tight band of a third of the tile's columns with at most one
  // beyond it: walls seen only part of the way up end at scattered heights, a ceiling in one.
  if (const auto down = DensestBand(h, -inf, global - 2.0 * tolerance, tolerance)) {
    if (down->support >= std::max(min_support, (n + 2) / 3) &&
        count_beyond(down->height + 3.0 * tolerance) <= 1) {
      return down;
    }
  }
  return std::nullopt;
}

// Heights from points are rounded to an eighth of the plane tolerance: a growing map's floor
// and ceiling then stay put while new points move their fit by less than that (every region of
// a live map has faces at them, and would be recomputed on each keyframe: on the built-in world
// the fit moves by about 1e-3 per keyframe), and are still a function of the points alone.
double RoundHeight(double h, double tolerance) {
  const double step = tolerance / 8.0;
  return step > 0.0 ? std::round(h / step) * step : h;
}

}  // namespace

std::pair<Vec3, Vec3> AxesAcross(const Vec3& up) {
  Vec3 e1 = up.unitOrthogonal();
  for (const Vec3 a : {Vec3::UnitX(), Vec3::UnitY()}) {
    const Vec3 e = a - a.dot(up) * up;
    if (e.norm() > 0.5) {
      e1 = e.normalized();
      break;
    }
  }
  return {e1, up.cross(e1)};
}

namespace {

// Tile-plane coordinates of x: (e1, e2) . (x - tile_origin).
Eigen::Vector2d PlaneCoordinates(const VerticalEstimate& v, const Vec3& x) {
  const std::pair<Vec3, Vec3> axes = AxesAcross(v.up);
  const Vec3& e1 = axes.first;
  const Vec3& e2 = axes.second;
  const Vec3 d = x - v.tile_origin;
  return {e1.dot(d), e2.dot(d)};
}

const VerticalEstimate::Tile* FindTile(const VerticalEstimate& v, long i, long j) {
  const auto it =
      std::lower_bound(v.tiles.begin(), v.tiles.end(), std::make_pair(i, j),
                       [](const VerticalEstimate::Tile& t, const std::pair<long, long>& k) {
                         return std::make_pair(t.i, t.j) < k;
                       });
  return it != v.tiles.end() && it->i == i && it->j == j ? &*it : nullptr;
}

// The tile holding x, where its own rectangle covers x.
const VerticalEstimate::Tile* TileOver(const VerticalEstimate& v, const Vec3& x) {
  if (v.tiles.empty()) return nullptr;
  const Eigen::Vector2d q = PlaneCoordinates(v, x);
  const VerticalEstimate::Tile* t = FindTile(v, static_cast<long>(std::floor(q.x() / v.tile_size)),
                                             static_cast<long>(std::floor(q.y() / v.tile_size)));
  if (t == nullptr || (q.array() < t->min.array()).any() || (q.array() > t->max.array()).any())
    return nullptr;
  return t;
}

}  // namespace

double VerticalEstimate::FloorAt(const Vec3& x) const {
  const Tile* t = TileOver(*this, x);
  return t ? t->floor_height : floor_height;
}

double VerticalEstimate::CeilingAt(const Vec3& x) const {
  const Tile* t = TileOver(*this, x);
  return t ? t->ceiling_height : ceiling_height;
}

double VerticalEstimate::LowestFloor() const {
  double f = floor_height;
  for (const Tile& t : tiles) f = std::min(f, t.floor_height);
  return f;
}

double VerticalEstimate::HighestCeiling() const {
  double c = ceiling_height;
  for (const Tile& t : tiles) c = std::max(c, t.ceiling_height);
  return c;
}

std::vector<VerticalEstimate::Patch> VerticalEstimate::PatchesNear(const Vec3& x,
                                                                   double reach) const {
  std::vector<Patch> out;
  if (tiles.empty()) return out;
  const std::pair<Vec3, Vec3> axes = AxesAcross(up);
  const Vec3& e1 = axes.first;
  const Vec3& e2 = axes.second;
  const Vec3 base = tile_origin - up.dot(tile_origin) * up;  // the plane's origin at height 0
  auto add = [&](double u0, double v0, double u1, double v1, double floor, double ceiling) {
    if (!(u1 > u0) || !(v1 > v0)) return;
    out.push_back({base + u0 * e1 + v0 * e2, (u1 - u0) * e1, (v1 - v0) * e2, floor, ceiling});
  };
  const Eigen::Vector2d q = PlaneCoordinates(*this, x);
  const long i0 = static_cast<long>(std::floor((q.x() - reach) / tile_size));
  const long i1 = static_cast<long>(std::floor((q.x() + reach) / tile_size));
  const long j0 = static_cast<long>(std::floor((q.y() - reach) / tile_size));
  const long j1 = static_cast<long>(std::floor((q.y() + reach) / tile_size));
  for (long i = i0; i <= i1; ++i) {
    for (long j = j0; j <= j1; ++j) {
      const double u0 = i * tile_size, u1 = u0 + tile_size, v0 = j * tile_size, v1 = v0 + tile_size;
      const Tile* t = FindTile(*this, i, j);
      if (t == nullptr) {
        add(u0, v0, u1, v1, floor_height, ceiling_height);
        continue;
      }
      const double a0 = std::max(u0, t->min.x()), a1 = std::min(u1, t->max.x());
      const double b0 = std::max(v0, t->min.y()), b1 = std::min(v1, t->max.y());
      add(a0, b0, a1, b1, t->floor_height, t->ceiling_height);
      // The rest of the tile around its own rectangle: four strips.
      add(u0, v0, a0, v1, floor_height, ceiling_height);
      add(a1, v0, u1, v1, floor_height, ceiling_height);
      add(a0, v0, a1, b0, floor_height, ceiling_height);
      add(a0, b1, a1, v1, floor_height, ceiling_height);
    }
  }
  return out;
}

void VerticalOptions::Validate() const {
  // Within the extent navspace supports (kMaxMapExtent): a plane at 1e308 overflowed the
  // regions' faces and every seed was reported blocked for a wrong reason.
  auto check_height = [](const char* field, const std::optional<double>& height,
                         const char* otherwise) {
    if (height && !(std::abs(*height) <= 1e15)) {
      throw OptionError(field, internal::ShortNumber(*height),
                        std::string("a finite height within 1e15, or ") + otherwise);
    }
  };
  check_height("vertical.floor_height", floor_height, "auto");
  check_height("vertical.ceiling_height", ceiling_height, "auto");
  check_height("vertical.held_floor_height", held_floor_height, "none");
  check_height("vertical.held_ceiling_height", held_ceiling_height, "none");
  if (up && !(up->allFinite() && up->norm() > 1e-9 && std::isfinite(up->norm()))) {
    throw OptionError("vertical.up", "non-finite or zero vector", "a finite nonzero direction");
  }
  if (plane_tolerance && !(*plane_tolerance > 0.0 && std::isfinite(*plane_tolerance))) {
    throw OptionError("vertical.plane_tolerance", internal::ShortNumber(*plane_tolerance),
                      "plane_tolerance > 0 and finite, or auto");
  }
  if (height_cap && !(*height_cap > 0.0 && std::isfinite(*height_cap))) {
    throw OptionError("vertical.height_cap", internal::ShortNumber(*height_cap),
                      "height_cap > 0 and finite, or auto");
  }
  if (!(max_plane_tilt_deg > 0.0 && max_plane_tilt_deg <= 45.0)) {
    throw OptionError("vertical.max_plane_tilt_deg", internal::ShortNumber(max_plane_tilt_deg),
                      "0 < max_plane_tilt_deg <= 45");
  }
  if (!(min_plane_support > 0.0 && min_plane_support <= 1.0)) {
    throw OptionError("vertical.min_plane_support", internal::ShortNumber(min_plane_support),
                      "0 < min_plane_support <= 1");
  }
  if (tile_size && !(*tile_size > 0.0 && std::isfinite(*tile_size))) {
    throw OptionError("vertical.tile_size", internal::ShortNumber(*tile_size),
                      "tile_size > 0 and finite, or auto");
  }
  if (min_tile_support < 3 || min_tile_support > 1000) {
    throw OptionError("vertical.min_tile_support", internal::ShortNumber(min_tile_support),
                      "3 <= min_tile_support <= 1000");
  }
  if (floor_height && ceiling_height && !(*floor_height < *ceiling_height)) {
    throw OptionError("vertical.ceiling_height", internal::ShortNumber(*ceiling_height),
                      "ceiling_height > floor_height");
  }
}

VerticalOptions ResolveVerticalOptions(const VerticalOptions& options, const MapScale& scale) {
  VerticalOptions o = options;
  // With floor and ceiling given nothing is fitted: no length is used.
  if (o.floor_height && o.ceiling_height) return o;
  if (!o.plane_tolerance) o.plane_tolerance = kPlaneTolerancePerSpread * scale.spread;
  if (!o.height_cap) o.height_cap = 1.5 * scale.spread;
  if (!o.tile_size && o.local_heights) o.tile_size = 16.0 * *o.plane_tolerance;
  return o;
}

UpEstimate EstimateUp(const Points& points, const Trajectory& trajectory, const MapScale& scale,
                      const std::optional<Vec3>& given,
                      const std::optional<double>& plane_tolerance) {
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  if (given) {
    VerticalOptions check;
    check.up = given;
    check.Validate();  // the rule of the option
  }
  UpEstimate out;

  // Camera estimate: the mean of the body frames' up axes (-y).
  Vec3 camera_sum = Vec3::Zero();
  int with_orientation = 0;
  for (const Pose& p : trajectory) {
    if (!p.has_orientation) continue;
    camera_sum += p.orientation * Vec3(0.0, -1.0, 0.0);
    ++with_orientation;
  }
  const bool camera_ok = with_orientation > 0 &&
                         with_orientation * 2 >= static_cast<int>(trajectory.size()) &&
                         camera_sum.norm() / with_orientation > 0.7;
  const Vec3 camera_up = camera_ok ? Vec3(camera_sum.normalized()) : Vec3::Zero();

  // Motion-plane estimate: the smallest principal axis of the positions.
  Vec3 mean = Vec3::Zero();
  for (const Pose& p : trajectory) mean += p.position;
  mean /= static_cast<double>(trajectory.size());
  Mat3 cov = Mat3::Zero();
  for (const Pose& p : trajectory) cov += (p.position - mean) * (p.position - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  // Planar: the middle axis well above the smallest, and above the solver's rounding (relative
  // to the largest), so a straight path is not planar in any units.
  const bool planar =
      trajectory.size() >= 3 && ev(1) > 10.0 * std::max(ev(0), 1e-12 * ev(2)) && ev(1) > 0.0;
  Vec3 plane_up = eig.eigenvectors().col(0).normalized();

  if (given) {
    // A vector of unit length to rounding stays as given, bit for bit: normalising it again can
    // move its last bits, and a live map that holds its up (given to each update) then saw the
    // up change by 1e-16 and computed every region afresh (11 of ORB-SLAM2's 179 keyframes).
    const bool unit =
        std::abs(given->squaredNorm() - 1.0) <= 8.0 * std::numeric_limits<double>::epsilon();
    out.up = unit ? *given : Vec3(given->normalized());
    out.source = "option";
  } else if (planar &&
             (!camera_ok || std::abs(plane_up.dot(camera_up)) > std::cos(25.0 * kDegree))) {
    if (camera_ok) {
      if (plane_up.dot(camera_up) < 0.0) plane_up = -plane_up;
    } else {
      // The floor is the nearer side: cameras ride closer to the floor or road than to any
      // ceiling. Compare the median distances of the points on either side of the path plane.
      std::vector<double> below, above;
      for (const Vec3& p : points) {
        const double h = plane_up.dot(p - mean);
        (h < 0.0 ? below : above).push_back(std::abs(h));
      }
      constexpr double kNone = std::numeric_limits<double>::infinity();
      if (Median(above, kNone) < Median(below, kNone)) plane_up = -plane_up;
    }
    out.up = plane_up;
    out.source = "motion plane";
  } else if (camera_ok) {
    out.up = camera_up;
    out.source = "camera axes";
  } else if (const auto plane = DominantPlaneNormal(
                 points, mean, plane_tolerance.value_or(kPlaneTolerancePerSpread * scale.spread))) {
    // A straight path without orientations: the dominant plane of the map (floor, road) is
    // taken as the ground, with the path on its upper side.
    out.up = *plane;
    if (out.up.dot(mean) < out.up.dot(MedianPointAlong(points, *plane))) out.up = -out.up;
    out.source = "dominant plane";
  } else {
    out.up = Vec3::UnitZ();
    out.source = "default";
  }
  return out;
}

namespace {

// Whether a held plane height stands against this estimate's fit: where the fit found no plane,
// or one within two plane tolerances of it.
bool Holds(const std::optional<double>& held, bool found, double fitted, double tolerance) {
  return held && (!found || std::abs(fitted - *held) <= 2.0 * tolerance);
}

}  // namespace

VerticalEstimate EstimateVertical(const Points& points, const Trajectory& trajectory,
                                  const MapScale& scale, const VerticalOptions& options) {
  options.Validate();
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  VerticalEstimate out;
  // The dominant plane's tolerance as resolved (0.1 x spread where auto): a live map's fixed
  // lengths then leave the estimate independent of the spread.
  const UpEstimate up = EstimateUp(points, trajectory, scale, options.up,
                                   ResolveVerticalOptions(options, scale).plane_tolerance);
  out.up = up.up;
  out.up_source = up.source;
  Vec3 mean = Vec3::Zero();
  for (const Pose& p : trajectory) mean += p.position;
  mean /= static_cast<double>(trajectory.size());

  out.path_min_height = std::numeric_limits<double>::infinity();
  out.path_max_height = -std::numeric_limits<double>::infinity();
  for (const Pose& p : trajectory) {
    const double h = out.up.dot(p.position);
    out.path_min_height = std::min(out.path_min_height, h);
    out.path_max_height = std::max(out.path_max_height, h);
  }
  const VerticalOptions resolved = ResolveVerticalOptions(options, scale);
  const bool fitted = !options.floor_height || !options.ceiling_height;
  const double tolerance = resolved.plane_tolerance.value_or(0.0);
  const double cap = resolved.height_cap.value_or(0.0);
  Points below, above;
  for (const Vec3& p : points) {
    const double h = out.up.dot(p);
    if (h < out.path_min_height) below.push_back(p);
    if (h > out.path_max_height) above.push_back(p);
  }
  const double tilt = options.max_plane_tilt_deg * kDegree;
  auto support = [&](const Points& side) {
    return std::max(20, static_cast<int>(std::ceil(options.min_plane_support * side.size())));
  };
  // Planes are fitted to the outermost point of each column, not to all points: a wall is as
  // dense at every height, and a horizontal slab through it would outvote a sparse ceiling.
  const double cell = 4.0 * tolerance;
  if (fitted) {
    below = ColumnExtremes(below, -out.up, cell);
    above = ColumnExtremes(above, out.up, cell);
  }
  if (options.floor_height) {
    out.floor_height = *options.floor_height;
  } else {
    const Plane floor = FitPerpendicularPlane(below, out.up, mean, tolerance, tilt, support(below));
    out.floor_from_points = floor.found;
    out.floor_support = floor.support;
    out.floor_height =
        floor.found ? RoundHeight(floor.height, tolerance) : out.path_min_height - cap;
    if (Holds(options.held_floor_height, floor.found, out.floor_height, tolerance) &&
        *options.held_floor_height < out.path_min_height) {
      out.floor_height = *options.held_floor_height;
      out.floor_from_points = true;
      out.floor_held = true;
    }
  }
  if (options.ceiling_height) {
    out.ceiling_height = *options.ceiling_height;
  } else {
    const Plane ceiling =
        FitPerpendicularPlane(above, out.up, mean, tolerance, tilt, support(above));
    out.ceiling_from_points = ceiling.found;
    out.ceiling_support = ceiling.support;
    out.ceiling_height =
        ceiling.found ? RoundHeight(ceiling.height, tolerance) : out.path_max_height + cap;
    if (Holds(options.held_ceiling_height, ceiling.found, out.ceiling_height, tolerance) &&
        *options.held_ceiling_height > out.path_max_height) {
      out.ceiling_height = *options.held_ceiling_height;
      out.ceiling_from_points = true;
      out.ceiling_held = true;
    }
  }

  // Floor and ceiling per tile, from the same column extremes.
  out.tile_size = resolved.tile_size.value_or(0.0);  // 0: no tiles
  out.tile_origin = trajectory.front().position;
  if (options.local_heights) {
    std::map<std::pair<long, long>, std::pair<std::vector<Extreme>, std::vector<Extreme>>> by_tile;
    auto tile_of = [&](const Eigen::Vector2d& q) {
      return std::make_pair(static_cast<long>(std::floor(q.x() / out.tile_size)),
                            static_cast<long>(std::floor(q.y() / out.tile_size)));
    };
    if (!options.floor_height && out.floor_from_points) {
      for (const Vec3& p : below) {
        const Eigen::Vector2d q = PlaneCoordinates(out, p);
        by_tile[tile_of(q)].first.push_back({-out.up.dot(p), q});
      }
    }
    if (!options.ceiling_height && out.ceiling_from_points) {
      for (const Vec3& p : above) {
        const Eigen::Vector2d q = PlaneCoordinates(out, p);
        by_tile[tile_of(q)].second.push_back({out.up.dot(p), q});
      }
    }
    for (const auto& [key, extremes] : by_tile) {
      VerticalEstimate::Tile tile{key.first, key.second, out.floor_height, out.ceiling_height, 0, 0,
                                  {},        {}};
      bool any = false;
      auto extend = [&](const Band& b) {
        tile.min = any ? Eigen::Vector2d(tile.min.cwiseMin(b.min)) : b.min;
        tile.max = any ? Eigen::Vector2d(tile.max.cwiseMax(b.max)) : b.max;
        any = true;
      };
      if (const auto f =
              LocalBand(extremes.first, -out.floor_height, tolerance, options.min_tile_support)) {
        tile.floor_height = RoundHeight(-f->height, tolerance);
        tile.floor_support = f->support;
        extend(*f);
      }
      if (const auto c =
              LocalBand(extremes.second, out.ceiling_height, tolerance, options.min_tile_support)) {
        tile.ceiling_height = RoundHeight(c->height, tolerance);
        tile.ceiling_support = c->support;
        extend(*c);
      }
      // A tile keeps a local height only where it leaves room above its floor.
      if (!any || !(tile.ceiling_height > tile.floor_height + tolerance)) continue;
      out.tiles.push_back(tile);
    }
  }
  return out;
}

}  // namespace navspace
