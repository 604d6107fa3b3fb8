#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "navspace/core/primitives.h"
#include "navspace/core/error.h"
#include "core/random_internal.h"
#include "world/scene_generator_internal.h"

namespace navspace::internal {
namespace {

constexpr double kMinObservedDepth = 0.1;
constexpr double kTruncation = 3.0;
constexpr double kFarFactorMin = 1.3, kFarFactorMax = 3.0;
constexpr double kMisleadingSeenFromMin = 0.5, kMisleadingSeenFromMax = 4.5;

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// A closed drive through waypoints with circular arcs of one radius at the turns.
class Drive {
 public:
  Drive(const std::vector<Vec2>& w, double radius) {
    const size_t m = w.size();
    NAVSPACE_DEMAND(m >= 3, "a drive needs at least 3 waypoints");
    std::vector<double> turn(m), tangent(m);
    for (size_t i = 0; i < m; ++i) {
      const Vec2 d_in = (w[i] - w[(i + m - 1) % m]).normalized();
      const Vec2 d_out = (w[(i + 1) % m] - w[i]).normalized();
      turn[i] = std::atan2(Cross(d_in, d_out), d_in.dot(d_out));
      if (std::abs(turn[i]) < 1e-9) turn[i] = 0.0;
      tangent[i] = turn[i] == 0.0 ? 0.0 : radius * std::tan(std::abs(turn[i]) / 2.0);
      // A waypoint the drive revisits is one turn centre (corner zone), listed once.
      if (turn[i] != 0.0 && std::find(turns_.begin(), turns_.end(), w[i]) == turns_.end()) {
        turns_.push_back(w[i]);
      }
    }
    NAVSPACE_DEMAND(turn[0] == 0.0, "the drive must start on a straight");
    Vec2 cur = w[0];
    for (size_t i = 0; i < m; ++i) {
      const size_t j = (i + 1) % m;
      const Vec2 e = (w[j] - w[i]).normalized();
      NAVSPACE_DEMAND(tangent[i] + tangent[j] <= (w[j] - w[i]).norm() + 1e-12,
                      "turn radius too large for the waypoint spacing");
      const Vec2 end = w[j] - tangent[j] * e;
      const double len = (end - cur).norm();
      if (len > 0.0) Add(Piece{false, cur, e, Vec2::Zero(), 0.0, 0.0, 0.0, len});
      if (tangent[j] > 0.0) {
        const double sign = turn[j] > 0.0 ? 1.0 : -1.0;
        const Vec2 centre = end + sign * radius * Vec2(-e.y(), e.x());
        const Vec2 rel = end - centre;
        Add(Piece{true, end, e, centre, radius, std::atan2(rel.y(), rel.x()), sign,
                  radius * std::abs(turn[j])});
        const Vec2 d_out = (w[(j + 1) % m] - w[j]).normalized();
        cur = w[j] + tangent[j] * d_out;
      } else {
        cur = w[j];
      }
    }
  }

  double Length() const { return length_; }
  const std::vector<Vec2>& turns() const { return turns_; }

  void At(double s, Vec2* pos, double* yaw) const {
    s = std::clamp(s, 0.0, length_);
    size_t k = 0;
    while (k + 1 < pieces_.size() && s > start_[k] + pieces_[k].length) ++k;
    const Piece& p = pieces_[k];
    const double ds = std::clamp(s - start_[k], 0.0, p.length);
    if (!p.arc) {
      *pos = p.p0 + ds * p.dir;
      *yaw = std::atan2(p.dir.y(), p.dir.x());
    } else {
      const double phi = p.phi0 + p.sign * ds / p.radius;
      *pos = p.centre + p.radius * Vec2(std::cos(phi), std::sin(phi));
      *yaw = phi + p.sign * kPi / 2.0;
    }
  }

 private:
  struct Piece {
    bool arc;
    Vec2 p0, dir;  // line: start and direction
    Vec2 centre;   // arc
    double radius, phi0, sign;
    double length;
  };
  void Add(const Piece& p) {
    start_.push_back(length_);
    pieces_.push_back(p);
    length_ += p.length;
  }
  std::vector<Piece> pieces_;
  std::vector<double> start_;
  double length_ = 0.0;
  std::vector<Vec2> turns_;
};

/// Camera-from-world rotation columns for heading yaw, ORB-SLAM axes (x right, y down, z fwd).
Mat3 CameraToWorld(double yaw) {
  Mat3 R;
  R.col(0) = Vec3(std::sin(yaw), -std::cos(yaw), 0.0);
  R.col(1) = Vec3(0.0, 0.0, -1.0);
  R.col(2) = Vec3(std::cos(yaw), std::sin(yaw), 0.0);
  return R;
}

struct Camera {
  Vec3 c;  // true centre
  Mat3 R;  // camera-to-world
  double s;
};

/// Consecutive poses, bounded so that one test can tell that none of them sees a point: their
/// centres lie within `radius` of `centre` and their optical axes within `spread` of `axis`.
struct CameraGroup {
  int begin, end;
  Vec3 centre, axis;
  double radius, spread;
  double x0, x1, y0, y1;  // the box of the poses' centres (x-y)
};
constexpr int kCameraGroupSize = 8;

struct Edge {
  Vec2 a, b;
};

/// An edge's axis-aligned box, widened by kEdgeBoxMargin: a segment whose box misses it cannot
/// cross the edge (the margin covers the crossing test's rounding).
struct EdgeBox {
  double x0, x1, y0, y1;
  /// Whether the box meets [x0, x1] x [y0, y1].
  bool Meets(double bx0, double bx1, double by0, double by1) const {
    return !(x0 > bx1 || x1 < bx0 || y0 > by1 || y1 < by0);
  }
};
constexpr double kEdgeBoxMargin = 1e-6;

struct Generated {
  Vec3 true_p;
  Vec3 measured;  // before drift
  int pose;
  PointKind kind;
  // Surface points: the poses that see the true point, visible_[visible_begin, visible_end).
  size_t visible_begin = 0, visible_end = 0;
};

class Generator {
 public:
  Generator(const SceneSpec& spec, const PointModel& model)
      : spec_(spec),
        m_(model),
        truth_(spec.truth),
        rng_(model.seed),
        drive_(spec.waypoints, model.turn_radius) {
    truth_.UpdateBounds();
    for (const auto* set : {&truth_.outer_boundaries, &truth_.obstacles}) {
      for (const Polygon2& poly : *set) {
        for (size_t i = 0; i < poly.size(); ++i) {
          const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
          edges_.push_back(Edge{a, b});
          edge_boxes_.push_back(EdgeBox{
              std::min(a.x(), b.x()) - kEdgeBoxMargin, std::max(a.x(), b.x()) + kEdgeBoxMargin,
              std::min(a.y(), b.y()) - kEdgeBoxMargin, std::max(a.y(), b.y()) + kEdgeBoxMargin});
        }
      }
    }
  }

  SyntheticWorld Run() {
    MakeDrive();
    GroupCameras();
    SampleWalls();
    SampleSteps();
    SamplePlan(false, m_.floor_density);
    SamplePlan(true, m_.ceiling_density);
    SampleZoneCeilings(m_.ceiling_density * (spec_.zone_ceiling_multiplier - 1.0));
    const int n_surface = static_cast<int>(gen_.size());
    const double rest = 1.0 - m_.far_outlier_fraction - m_.misleading_fraction;
    const int n_far = static_cast<int>(std::llround(m_.far_outlier_fraction * n_surface / rest));
    const int n_mis = static_cast<int>(std::llround(m_.misleading_fraction * n_surface / rest));
    AddFarOutliers(n_surface, n_far);
    AddMisleading(n_mis);
    return Assemble();
  }

 private:
  void MakeDrive() {
    const double length = drive_.Length();
    const int n = std::max(1, static_cast<int>(std::ceil(length / m_.pose_spacing - 1e-9)));
    const Vec3 u = DriftDirection();
    for (int k = 0; k <= n; ++k) {
      const double s = length * k / n;
      Vec2 xy;
      double yaw = 0.0;
      drive_.At(s, &xy, &yaw);
      Camera cam{Vec3(xy.x(), xy.y(), truth_.floor_z + m_.camera_height), CameraToWorld(yaw), s};
      Pose pose;
      pose.timestamp = s / m_.speed;
      pose.position = cam.c;
      pose.orientation = Eigen::Quaterniond(cam.R).normalized();
      pose.has_orientation = true;
      true_traj_.push_back(pose);
      pose.position += Drift(s, u);
      est_traj_.push_back(pose);
      cams_.push_back(cam);
    }
  }

  void GroupCameras() {
    cos_view_ = 1.0 / std::sqrt(1.0 + m_.tan_half_fov_x * m_.tan_half_fov_x +
                                m_.tan_half_fov_y * m_.tan_half_fov_y);
    const int n = static_cast<int>(cams_.size());
    for (int begin = 0; begin < n; begin += kCameraGroupSize) {
      CameraGroup g{begin,
                    std::min(n, begin + kCameraGroupSize),
                    Vec3::Zero(),
                    Vec3::Zero(),
                    0,
                    0,
                    std::numeric_limits<double>::infinity(),
                    -std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity(),
                    -std::numeric_limits<double>::infinity()};
      for (int k = g.begin; k < g.end; ++k) {
        g.centre += cams_[k].c;
        g.axis += cams_[k].R.col(2);
        g.x0 = std::min(g.x0, cams_[k].c.x());
        g.x1 = std::max(g.x1, cams_[k].c.x());
        g.y0 = std::min(g.y0, cams_[k].c.y());
        g.y1 = std::max(g.y1, cams_[k].c.y());
      }
      g.centre /= g.end - g.begin;
      g.axis = g.axis.norm() > 1e-9 ? g.axis.normalized() : Vec3::UnitX();
      for (int k = g.begin; k < g.end; ++k) {
        g.radius = std::max(g.radius, (cams_[k].c - g.centre).norm());
        g.spread = std::max(g.spread, (cams_[k].R.col(2) - g.axis).norm());
      }
      groups_.push_back(g);
    }
  }

  /// False only if no pose of the group can see p. A pose sees p only where p's depth, its axis
  /// f times p - c, lies within the depth range and is at least cos_view_ |p - c| (the view's
  /// corners are its widest angle). That depth differs from axis times p - centre by at most
  /// spread |p - centre| + radius, and |p - c| >= |p - centre| - radius; the margin covers
  /// rounding. Skipping a group changes nothing but the time: its poses would all fail InView.
  bool MaySee(const CameraGroup& g, const Vec3& p) const {
    const Vec3 d = p - g.centre;
    const double r = d.norm(), depth = g.axis.dot(d), slack = g.spread * r + g.radius + 1e-6;
    return depth + slack >= std::max(m_.min_depth, cos_view_ * (r - g.radius)) &&
           depth - slack <= m_.max_depth;
  }

  Vec3 Drift(double s, const Vec3& u) const {
    return m_.drift_max * std::sin(kPi * s / drive_.Length()) * u;
  }

  /// 1 within corner_zone_radius of a turn, 0 beyond twice that, linear between.
  double CornerWeight(const Vec2& q) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec2& t : drive_.turns()) d = std::min(d, (q - t).norm());
    const double r = m_.corner_zone_radius;
    return std::clamp((2.0 * r - d) / r, 0.0, 1.0);
  }

  /// The camera-frame coordinates one by one, depth first: most poses fail on it alone.
  bool InView(const Camera& cam, const Vec3& p) const {
    const Vec3 d = p - cam.c;
    const double z = cam.R.col(2).dot(d);
    if (z < m_.min_depth || z > m_.max_depth) return false;
    return std::abs(cam.R.col(0).dot(d)) <= m_.tan_half_fov_x * z &&
           std::abs(cam.R.col(1).dot(d)) <= m_.tan_half_fov_y * z;
  }

  /// True if the segment camera -> p crosses a wall before reaching p (the x-y projection crosses
  /// a polygon edge), or runs above ceiling_z outside a ceiling zone (through the slab over a
  /// lower part: its part above ceiling_z must lie in one zone, which is convex).
  bool Occluded(const Vec3& c3, const Vec3& p3, const std::vector<int>* edges = nullptr) const {
    if (CrossesEdge(c3, p3, edges)) return true;
    const double top = std::max(c3.z(), p3.z());
    if (truth_.ceiling_zones.empty() || top <= truth_.ceiling_z) return false;
    const double t = (truth_.ceiling_z - c3.z()) / (p3.z() - c3.z());  // where z = ceiling_z
    const double t0 = c3.z() > truth_.ceiling_z ? 0.0 : t, t1 = p3.z() > truth_.ceiling_z ? 1.0 : t;
    // Ends nudged inwards: p may lie on a zone's edge (a point of the step).
    const Vec2 q0 = (c3 + (t0 + 1e-9) * (p3 - c3)).head<2>(),
               q1 = (c3 + (t1 - 1e-9) * (p3 - c3)).head<2>();
    for (const CeilingZone& z : truth_.ceiling_zones) {
      if (PolygonContains(z.area, q0) && PolygonContains(z.area, q1)) return false;
    }
    return true;
  }

  /// With `edges`, only those (ascending): the edges whose boxes meet the segment's box must be
  /// among them.
  bool CrossesEdge(const Vec3& c3, const Vec3& p3, const std::vector<int>* edges = nullptr) const {
    const Vec2 c = c3.head<2>(), d = p3.head<2>() - c;
    const double x0 = std::min(c3.x(), p3.x()), x1 = std::max(c3.x(), p3.x());
    const double y0 = std::min(c3.y(), p3.y()), y1 = std::max(c3.y(), p3.y());
    const size_t count = edges != nullptr ? edges->size() : edges_.size();
    for (size_t j = 0; j < count; ++j) {
      const size_t i = edges != nullptr ? static_cast<size_t>((*edges)[j]) : j;
      if (!edge_boxes_[i].Meets(x0, x1, y0, y1)) continue;
      const Edge& e = edges_[i];
      const Vec2 f = e.b - e.a;
      const double den = Cross(d, f);
      if (std::abs(den) < 1e-15) continue;
      const Vec2 w = e.a - c;
      const double t = Cross(w, f) / den;
      const double u = Cross(w, d) / den;
      if (t > 1e-9 && t < 1.0 - 1e-9 && u >= 0.0 && u <= 1.0) return true;
    }
    return false;
  }

  /// The edges whose boxes meet the box of the group's centres and p (x-y), into group_edges_:
  /// every sight line from the group to p lies in that box, so these are all its tests need.
  void GroupEdges(const CameraGroup& g, const Vec3& p) {
    const double x0 = std::min(g.x0, p.x()), x1 = std::max(g.x1, p.x());
    const double y0 = std::min(g.y0, p.y()), y1 = std::max(g.y1, p.y());
    group_edges_.clear();
    for (size_t i = 0; i < edges_.size(); ++i) {
      if (edge_boxes_[i].Meets(x0, x1, y0, y1)) group_edges_.push_back(static_cast<int>(i));
    }
  }

  bool Sees(int k, const Vec3& p) const { return InView(cams_[k], p) && !Occluded(cams_[k].c, p); }

  /// Generates a surface point at p (true), if some pose sees it.
  void AddSurface(const Vec3& p) {
    const double w = CornerWeight(p.head<2>());
    if (!rng_.Bernoulli(1.0 - (1.0 - m_.corner_density_factor) * w)) return;
    Generated g;
    const size_t first = visible_.size();
    weight_.clear();
    for (const CameraGroup& group : groups_) {
      if (!MaySee(group, p)) continue;
      bool listed = false;  // group_edges_ made for this group (once a pose has p in view)
      for (int k = group.begin; k < group.end; ++k) {
        if (!InView(cams_[k], p)) continue;
        if (!listed) {
          GroupEdges(group, p);
          listed = true;
        }
        if (!Occluded(cams_[k].c, p, &group_edges_)) {
          visible_.push_back(k);
          weight_.push_back(1.0 / std::max(1e-6, (p - cams_[k].c).norm()));
        }
      }
    }
    if (visible_.size() == first) return;
    const std::vector<double>& weight = weight_;
    const double total = std::accumulate(weight.begin(), weight.end(), 0.0);
    double pick = rng_.Uniform() * total;
    size_t idx = 0;
    while (idx + 1 < weight.size() && pick >= weight[idx]) pick -= weight[idx++];
    g.pose = visible_[first + idx];
    // Only the seeing poses within the observation window of the measuring one are ever looked
    // up again (Assemble): the rest go, so the list stays a few entries a point (it grew to
    // hundreds of thousands, whose growth and copies took about a third of the world's making).
    {
      const auto all = visible_.begin() + static_cast<std::ptrdiff_t>(first);
      const long long window = m_.observation_window;
      const auto lo = std::lower_bound(all, visible_.end(), g.pose - window);
      const auto hi = std::upper_bound(lo, visible_.end(), g.pose + window);
      visible_.erase(hi, visible_.end());  // iterators before hi stay valid
      visible_.erase(all, lo);
    }
    g.visible_begin = first;
    g.visible_end = visible_.size();
    const Vec3 c = cams_[g.pose].c;
    const double range = (p - c).norm();
    const Vec3 dir = (p - c) / range;
    const double k_noise = 1.0 + (m_.corner_noise_factor - 1.0) * w;
    const double sigma = (m_.depth_noise_a + m_.depth_noise_b * range * range) * k_noise;
    const double measured_range =
        std::max(range + sigma * rng_.TruncatedNormal(kTruncation), 0.5 * range);
    Vec3 e1 = dir.cross(Vec3::UnitZ());
    if (e1.norm() < 1e-6) e1 = dir.cross(Vec3::UnitX());
    e1.normalize();
    const Vec3 e2 = dir.cross(e1);
    const double sigma_lat = m_.lateral_noise * range * k_noise;
    g.true_p = p;
    // One draw per statement, e2's first (the order GCC happened to use): the operands of + are
    // unsequenced, and Clang drew them the other way round, a different world.
    const double lat2 = rng_.TruncatedNormal(kTruncation);
    const double lat1 = rng_.TruncatedNormal(kTruncation);
    g.measured = c + measured_range * dir + sigma_lat * lat1 * e1 + sigma_lat * lat2 * e2;
    g.kind = PointKind::kSurface;
    gen_.push_back(std::move(g));
  }

  bool InPatch(const std::vector<WallPatch>& patches, int wall, double t, double z) const {
    for (const WallPatch& p : patches) {
      if (p.wall == wall && t >= p.t0 && t <= p.t1 && z >= p.z0 && z <= p.z1) return true;
    }
    return false;
  }

  void SampleWallRect(int wall, double t0, double t1, double z0, double z1, double density) {
    const WallSegment& ws = truth_.walls[wall];
    const long count = std::lround((t1 - t0) * (z1 - z0) * density);
    for (long i = 0; i < count; ++i) {
      const double t = rng_.Uniform(t0, t1);
      const double z = rng_.Uniform(z0, z1);
      if (InPatch(spec_.barren, wall, t, z)) continue;
      const Vec2 q = ws.a + t * ws.Direction();
      AddSurface(Vec3(q.x(), q.y(), z));
    }
  }

  void SampleWalls() {
    for (int i = 0; i < static_cast<int>(truth_.walls.size()); ++i) {
      // A wall under a ceiling zone reaches up to the zone's ceiling.
      const WallSegment& w = truth_.walls[i];
      const Vec2 inside = 0.5 * (w.a + w.b) + 1e-6 * w.InwardNormal();
      SampleWallRect(i, 0.0, w.Length(), truth_.floor_z, truth_.CeilingAt(inside), m_.wall_density);
    }
    // Posters: extra candidates so the total density there is textured_multiplier times the wall's.
    for (const WallPatch& p : spec_.textured) {
      SampleWallRect(p.wall, p.t0, p.t1, p.z0, p.z1,
                     m_.wall_density * (m_.textured_multiplier - 1.0));
    }
  }

  /// The steps up to each ceiling zone: vertical faces from ceiling_z to the zone's ceiling over
  /// the parts of its edges that lie inside the floor plan (not on a wall), as dense as walls.
  void SampleSteps() {
    for (const CeilingZone& zone : truth_.ceiling_zones) {
      const size_t n = zone.area.size();
      for (size_t k = 0; k < n; ++k) {
        const Vec2 a = zone.area[k], b = zone.area[(k + 1) % n];
        const double length = (b - a).norm(), height = zone.ceiling_z - truth_.ceiling_z;
        const long count = std::lround(length * height * m_.wall_density);
        for (long i = 0; i < count; ++i) {
          const Vec2 q = a + rng_.Uniform() * (b - a);
          const double z = rng_.Uniform(truth_.ceiling_z, zone.ceiling_z);
          if (truth_.DistanceToEdges2D(q) < 1e-9) continue;  // on a wall: sampled with it
          AddSurface(Vec3(q.x(), q.y(), z));
        }
      }
    }
  }

  /// Extra ceiling candidates over each ceiling zone, `density` per m^2.
  void SampleZoneCeilings(double density) {
    for (const CeilingZone& zone : truth_.ceiling_zones) {
      Eigen::AlignedBox2d box;
      for (const Vec2& v : zone.area) box.extend(v);
      const long count = std::lround(PolygonArea(zone.area) * density);
      for (long i = 0; i < count;) {
        const double y =
            rng_.Uniform(box.min().y(), box.max().y());  // y first: see Rng::UnitVector
        const Vec2 q(rng_.Uniform(box.min().x(), box.max().x()), y);
        if (!PolygonContains(zone.area, q)) continue;
        ++i;
        AddSurface(Vec3(q.x(), q.y(), zone.ceiling_z));
      }
    }
  }

  /// Floor (false) or ceiling (true) points over the floor plan, the ceiling at its local height.
  void SamplePlan(bool ceiling, double density) {
    double area = 0.0;
    for (const Polygon2& poly : truth_.outer_boundaries) area += PolygonArea(poly);
    for (const Polygon2& poly : truth_.obstacles) area -= PolygonArea(poly);
    const long count = std::lround(area * density);
    const Eigen::AlignedBox3d& b = truth_.bounds;
    for (long i = 0; i < count;) {
      const double y = rng_.Uniform(b.min().y(), b.max().y());  // y first: see Rng::UnitVector
      const Vec2 q(rng_.Uniform(b.min().x(), b.max().x()), y);
      if (!truth_.IsFree2D(q)) continue;
      ++i;
      AddSurface(Vec3(q.x(), q.y(), ceiling ? truth_.CeilingAt(q) : truth_.floor_z));
    }
  }

  void AddFarOutliers(int n_surface, int count) {
    if (n_surface == 0) return;
    long attempts = 0;
    for (int added = 0; added < count;) {
      NAVSPACE_DEMAND(++attempts < 1000L * (count + 1), "far outliers cannot be placed");
      const Generated& src = gen_[rng_.Index(static_cast<std::uint64_t>(n_surface))];
      const Vec3 c = cams_[src.pose].c;
      for (int attempt = 0; attempt < 20; ++attempt) {
        const Vec3 p = c + rng_.Uniform(kFarFactorMin, kFarFactorMax) * (src.true_p - c);
        if (truth_.IsFree(p)) continue;
        gen_.push_back(Generated{p, p, src.pose, PointKind::kFarOutlier, {}});
        ++added;
        break;
      }
    }
  }

  double PathDistance(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k + 1 < cams_.size(); ++k) {
      best = std::min(best, DistanceToSegment(p, cams_[k].c, cams_[k + 1].c));
    }
    return best;
  }

  void AddMisleading(int count) {
    const int n_poses = static_cast<int>(cams_.size());
    const long max_attempts = 10000L * std::max(1, count);
    int added = 0;
    for (long attempt = 0; added < count && attempt < max_attempts; ++attempt) {
      const int j = static_cast<int>(rng_.Index(static_cast<std::uint64_t>(n_poses)));
      const double r = rng_.Uniform(m_.misleading_min_distance, m_.misleading_max_distance);
      const Vec3 p = cams_[j].c + r * rng_.UnitVector();
      if (!truth_.IsFree(p)) continue;
      const double d = PathDistance(p);
      if (d < m_.misleading_min_distance || d > m_.misleading_max_distance) continue;
      std::vector<int> observers;
      for (int k = j - 1; k >= 0 && cams_[j].s - cams_[k].s <= kMisleadingSeenFromMax; --k) {
        if (cams_[j].s - cams_[k].s >= kMisleadingSeenFromMin && Sees(k, p)) observers.push_back(k);
      }
      if (observers.empty()) continue;
      const int k = observers[rng_.Index(observers.size())];
      gen_.push_back(Generated{p, p, k, PointKind::kMisleading, {}});
      ++added;
    }
    if (added < count) {
      throw OptionError("SquareLoopOptions.misleading_fraction", std::to_string(count) + " points",
                        "misleading points must be placeable in view of the camera (field of "
                        "view and depth range too small for misleading_min/max_distance)");
    }
  }

  SyntheticWorld Assemble() {
    std::vector<size_t> order(gen_.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return gen_[a].pose < gen_[b].pose; });
    SyntheticWorld world;
    world.truth = truth_;
    world.trajectory = est_traj_;
    world.true_trajectory = true_traj_;
    world.barren = spec_.barren;
    world.textured = spec_.textured;
    world.turns = drive_.turns();
    const Vec3 u = DriftDirection();
    const int n_poses = static_cast<int>(cams_.size());
    world.map.points.reserve(gen_.size());
    world.true_points.reserve(gen_.size());
    world.point_kind.reserve(gen_.size());
    world.map.observations.reserve(gen_.size() *
                                   static_cast<size_t>(std::max(1, m_.max_observations_per_point)));
    for (size_t idx : order) {
      const Generated& g = gen_[idx];
      const int id = static_cast<int>(world.map.points.size());
      const Vec3 measured = g.measured + Drift(cams_[g.pose].s, u);
      world.map.points.push_back(measured);
      world.true_points.push_back(g.true_p);
      world.point_kind.push_back(g.kind);
      world.map.observations.push_back(Observation{g.pose, id});
      int observed = 1;
      for (int off = 1; off <= m_.observation_window && observed < m_.max_observations_per_point;
           ++off) {
        for (const int j : {g.pose - off, g.pose + off}) {
          if (j < 0 || j >= n_poses || observed >= m_.max_observations_per_point) continue;
          const bool sees = g.kind == PointKind::kSurface
                                ? std::binary_search(visible_.begin() + g.visible_begin,
                                                     visible_.begin() + g.visible_end, j)
                                : InView(cams_[j], g.measured);
          if (!sees) continue;
          const Pose& est = est_traj_[j];
          const double depth = (est.orientation.conjugate() * (measured - est.position)).z();
          if (depth < kMinObservedDepth) continue;
          world.map.observations.push_back(Observation{j, id});
          ++observed;
        }
      }
    }
    return world;
  }

  const SceneSpec& spec_;
  const PointModel m_;
  GroundTruth truth_;
  Rng rng_;
  Drive drive_;
  std::vector<Edge> edges_;
  std::vector<EdgeBox> edge_boxes_;  // edges_'s boxes, in its order
  std::vector<Camera> cams_;
  double cos_view_ = 0.0;            // cosine of the widest angle from the axis a pose sees
  std::vector<CameraGroup> groups_;  // cams_ in groups of kCameraGroupSize, in order
  Trajectory true_traj_, est_traj_;
  std::vector<Generated> gen_;
  std::vector<int> visible_;      // every surface point's seeing poses, one after another
  std::vector<double> weight_;    // AddSurface's scratch: the seeing poses' weights
  std::vector<int> group_edges_;  // AddSurface's scratch: GroupEdges
};

}  // namespace

Vec3 DriftDirection() { return Vec3(2.0, 1.5, 0.25).normalized(); }

SyntheticWorld GenerateWorld(const SceneSpec& spec, const PointModel& model) {
  return Generator(spec, model).Run();
}

}  // namespace navspace::internal
