#include "navspace/core/primitives.h"
#include "navspace/inflation/iris.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "inflation/iris_internal.h"
#include "navspace/core/error.h"

namespace navspace {
namespace {

// Rotates the unit normal `a` of a plane through `p` about p, by the smallest angle that puts
// `target` at least `required` inside (a . (p - target) >= required). False if impossible.
bool RotateToKeep(Vec3* a, const Vec3& p, const Vec3& target, double required) {
  const Vec3 w = p - target;
  const double len = w.norm();
  if (!(len > required)) return false;
  if (a->dot(w) >= required) return true;
  const Vec3 wh = w / len;
  // Aim slightly past the boundary so round-off cannot undo it.
  const double c = std::min(1.0, required / len + 1e-9);
  Vec3 e = *a - a->dot(wh) * wh;
  if (e.norm() < 1e-12) {
    e = wh.unitOrthogonal();
  }
  e.normalize();
  *a = c * wh + std::sqrt(std::max(0.0, 1.0 - c * c)) * e;
  return a->dot(w) >= required * (1.0 - 1e-12);
}

double SquaredDistanceToSegment(const Vec3& x, const Vec3& p, const Vec3& q) {
  return (ClosestPointOnSegment(x, p, q) - x).squaredNorm();
}

// Closest points of the segments [p0, p1] and [q0, q1]: *x on the first, *y on the second.
void ClosestPointsOfSegments(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                             Vec3* x, Vec3* y) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 0.0 && e <= 0.0) {
    // Both points.
  } else if (a <= 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *x = p0 + s * d1;
  *y = q0 + t * d2;
}

// Squared distances in an ellipsoid's unit-ball metric, |Q (x - d)|^2 with Q = C^-1, in the one
// arithmetic both the face step and the replay test use (their keys must agree to the bit).
struct PointMetric {
  double q00, q01, q02, q11, q12, q22, dx, dy, dz;
  PointMetric(const Mat3& Q, const Vec3& d)
      : q00(Q(0, 0)),
        q01(Q(0, 1)),
        q02(Q(0, 2)),
        q11(Q(1, 1)),
        q12(Q(1, 2)),
        q22(Q(2, 2)),
        dx(d.x()),
        dy(d.y()),
        dz(d.z()) {}
  double Key(double x, double y, double z) const {
    const double px = x - dx, py = y - dy, pz = z - dz;
    const double u = q00 * px + q01 * py + q02 * pz;
    const double v = q01 * px + q11 * py + q12 * pz;
    const double w = q02 * px + q12 * py + q22 * pz;
    return u * u + v * v + w * w;
  }
};

// A segment's point nearest d in the metric of Q (closed form: w = Q (a - d), v = Q (b - a), t
// = clamp(-w . v / |v|^2, 0, 1)), in the one arithmetic of the face step's keys, its chosen
// obstacle and the replay test, written out so the face step computes every wall's key in one
// loop over its arrays.
struct SegmentMetric {
  double q00, q01, q02, q10, q11, q12, q20, q21, q22, dx, dy, dz;
  SegmentMetric(const Mat3& Q, const Vec3& d)
      : q00(Q(0, 0)),
        q01(Q(0, 1)),
        q02(Q(0, 2)),
        q10(Q(1, 0)),
        q11(Q(1, 1)),
        q12(Q(1, 2)),
        q20(Q(2, 0)),
        q21(Q(2, 1)),
        q22(Q(2, 2)),
        dx(d.x()),
        dy(d.y()),
        dz(d.z()) {}
  // The squared distance; the nearest point's parameter t in *t.
  double Key(double ax, double ay, double az, double bx, double by, double bz, double* t) const {
    const double px = ax - dx, py = ay - dy, pz = az - dz;
    const double ex = bx - ax, ey = by - ay, ez = bz - az;
    // The third row summed as Eigen 3.4's vectorised product of a 3 x 3 matrix sums it (the
    // keys as they were before this was written out, so the regions are the same to the bit).
    const double wx = q00 * px + q01 * py + q02 * pz;
    const double wy = q10 * px + q11 * py + q12 * pz;
    const double wz = q20 * px + (q21 * py + q22 * pz);
    const double vx = q00 * ex + q01 * ey + q02 * ez;
    const double vy = q10 * ex + q11 * ey + q12 * ez;
    const double vz = q20 * ex + (q21 * ey + q22 * ez);
    const double vv = vx * vx + vy * vy + vz * vz;
    *t = vv > 0.0 ? std::clamp(-(wx * vx + wy * vy + wz * vz) / vv, 0.0, 1.0) : 0.0;
    const double ux = wx + *t * vx, uy = wy + *t * vy, uz = wz + *t * vz;
    return ux * ux + uy * uy + uz * uz;
  }
};

// The point of segment g nearest d in the metric of Q, and its squared distance in *key.
Vec3 SegmentTouch(const Mat3& Q, const Vec3& d, const Segment& g, double* key) {
  double t = 0.0;
  *key = SegmentMetric(Q, d).Key(g.a.x(), g.a.y(), g.a.z(), g.b.x(), g.b.y(), g.b.z(), &t);
  return g.a + t * (g.b - g.a);
}

// The smallest over the segment's two ends of n . x, as the face step's retire pass computes it
// (a point is a segment with equal ends).
double RetireLow(const Vec3& n, const Vec3& x0, const Vec3& x1) {
  const double nx = n.x(), ny = n.y(), nz = n.z();
  const double lo0 = nx * x0.x() + ny * x0.y() + nz * x0.z();
  const double lo1 = nx * x1.x() + ny * x1.y() + nz * x1.z();
  return std::min(lo0, lo1);
}

// The scale of an inflation (the largest distance from the seed to a bounding face), the
// clearance the seed keeps inside its faces, and what any obstacle must stay from it; and the
// tests of an obstacle against the seed and the segment to the next seed, in the one arithmetic
// the inflation and its replay share.
struct SeedClearance {
  double half_extent = 0.0, clearance = 0.0, need = 0.0;
  // Squared, as every point is tested: a point within rounding of `need` that passes here still
  // cannot get a face keeping the seed `need` inside, and blocks it there.
  double need_squared = 0.0;
  // For the segment to the next seed, a hair wider: a point within rounding of `need` of it
  // counts as on it (its faces are rotated to keep it `need` inside).
  double segment_need_squared = 0.0;
  SeedClearance(const Polytope& bounds, const Vec3& seed, const InflationOptions& options) {
    for (int i = 0; i < bounds.num_faces(); ++i) {
      half_extent = std::max(half_extent, bounds.b()(i) - bounds.A().row(i).dot(seed));
    }
    clearance = options.seed_clearance_fraction * half_extent;
    need = options.margin + clearance;
    need_squared = need * need;
    segment_need_squared = need * need * (1.0 + 1e-9) + 1e-300;
    far_squared = 4.0 * segment_need_squared;
  }
  bool Blocks(const Vec3& p, const Vec3& seed) const {
    return (p - seed).squaredNorm() <= need_squared;
  }
  // The segment tests first ask whether the boxes of the two are twice `need` apart (no nearer
  // than the segments, and cheaper: most obstacles in reach are far from the seed), which leaves
  // the answer as it was: a distance at least twice `need` cannot come out below it by rounding
  // (unless `need` itself is within rounding of the coordinates, a clearance fraction near
  // 1e-15, where the box test gives the true answer and the distance may not).
  bool Blocks(const Segment& g, const Vec3& seed) const {
    if (BoxesApart(g.a, g.b, seed, seed)) return false;
    return SquaredDistanceToSegment(seed, g.a, g.b) <= need_squared;
  }
  bool BlocksSegment(const Vec3& p, const Vec3& seed, const Vec3& next) const {
    if (BoxesApart(p, p, seed, next)) return false;
    return SquaredDistanceToSegment(p, seed, next) <= segment_need_squared;
  }
  bool BlocksSegment(const Segment& g, const Vec3& seed, const Vec3& next) const {
    if (BoxesApart(g.a, g.b, seed, next)) return false;
    Vec3 x, y;
    ClosestPointsOfSegments(g.a, g.b, seed, next, &x, &y);
    return (x - y).squaredNorm() <= segment_need_squared;
  }

 private:
  // Whether the boxes of [a0, a1] and [b0, b1] are more than twice `need` apart.
  bool BoxesApart(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) const {
    double gap = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double g = std::max({std::min(b0[d], b1[d]) - std::max(a0[d], a1[d]),
                                 std::min(a0[d], a1[d]) - std::max(b0[d], b1[d]), 0.0});
      gap += g * g;
    }
    return gap > far_squared;
  }
  double far_squared = 0.0;
};

struct PlaneContext {
  const Vec3& seed;
  const Vec3* keep_next;  // nullptr where the segment is not kept
  double margin;
  double clearance;
};

// The obstacles of one step: points, then segments, under one index (segment j is points.size() +
// j).
struct ObstacleSet {
  const Points& points;
  const Segments& segments;
  int size() const { return static_cast<int>(points.size() + segments.size()); }
  bool is_segment(int i) const { return i >= static_cast<int>(points.size()); }
  const Segment& segment(int i) const { return segments[i - points.size()]; }
  // min over the obstacle of a . x.
  double Lowest(const Vec3& a, int i) const {
    if (!is_segment(i)) return a.dot(points[i]);
    const Segment& g = segment(i);
    return std::min(a.dot(g.a), a.dot(g.b));
  }
  // A bound on |x|_1 over the obstacle, for rounding allowances.
  double L1(int i) const {
    if (!is_segment(i)) return points[i].cwiseAbs().sum();
    const Segment& g = segment(i);
    return std::max(g.a.cwiseAbs().sum(), g.b.cwiseAbs().sum());
  }
};

// True iff one face of P has the whole obstacle at least `margin` beyond it. For a point this is
// exactly SignedViolation >= margin. Faces are tried from *hint on where given (the answer is the
// same in any order), and *hint is set to the face found.
bool BeyondAFace(const Polytope& P, const ObstacleSet& obs, int i, double margin,
                 int* hint = nullptr) {
  if (!obs.is_segment(i)) return P.SignedViolationBelow(obs.points[i], margin, hint) >= margin;
  const Segment& g = obs.segment(i);
  const Polytope::MatrixX3& A = P.A();
  const int m = P.num_faces();
  const int start = hint != nullptr && *hint >= 0 && *hint < m ? *hint : 0;
  for (int k = 0, f = start; k < m; ++k, f = f + 1 == m ? 0 : f + 1) {
    const double lo = std::min(A.row(f).dot(g.a), A.row(f).dot(g.b)) - P.b()(f);
    if (lo >= margin) {
      if (hint != nullptr) *hint = f;
      return true;
    }
  }
  return false;
}

// Picks the face normal for obstacle segment `g` touched at `p` (normal `a` from the ellipsoid):
// the smallest rotation that keeps the seed `need` inside where it works for the whole segment,
// else the normal from the segment's point nearest the seed (which always works where the seed
// is `need` clear of the segment). Then, as for points, the next seed where possible.
bool SegmentNormal(const Segment& g, const Vec3& p, const PlaneContext& ctx, double need, Vec3* a,
                   bool* next_kept) {
  auto clear_of = [&](const Vec3& n, const Vec3& x) {
    return std::min(n.dot(g.a - x), n.dot(g.b - x));
  };
  if (!RotateToKeep(a, p, ctx.seed, need) || clear_of(*a, ctx.seed) < need) {
    const Vec3 c = ClosestPointOnSegment(ctx.seed, g.a, g.b) - ctx.seed;
    if (!(c.norm() > need)) return false;
    *a = c.normalized();
    if (clear_of(*a, ctx.seed) < need * (1.0 - 1e-12)) return false;
  }
  if (ctx.keep_next != nullptr && *next_kept && clear_of(*a, *ctx.keep_next) < need) {
    // The normal between the closest points of the obstacle and the kept segment separates
    // the two by their distance, where that is enough.
    Vec3 x, y;
    ClosestPointsOfSegments(g.a, g.b, ctx.seed, *ctx.keep_next, &x, &y);
    const Vec3 c = x - y;
    if (c.norm() > 0.0 && clear_of(c.normalized(), ctx.seed) >= need &&
        clear_of(c.normalized(), *ctx.keep_next) >= need) {
      *a = c.normalized();
    } else {
      *next_kept = false;
    }
  }
  return true;
}

// Obstacles as arrays, for the face step's passes: their two ends (equal for a point, which
// then gives the same minimum as a segment) and their index in the ObstacleSet, points first.
// Built once per inflation: every round starts from the same bounds, so the same obstacles.
struct ObstacleArrays {
  std::vector<double> x0, y0, z0, x1, y1, z1;
  std::vector<int> index;
  size_t num_points = 0;
  size_t size() const { return index.size(); }
  bool any_segment() const { return num_points < size(); }
  // The obstacles of `which` (ascending: the face step's ties go to the first) not `margin`
  // beyond a face of P.
  void Assign(const ObstacleSet& obs, const std::vector<int>& which, const Polytope& P,
              double margin) {
    NAVSPACE_DEMAND(std::is_sorted(which.begin(), which.end()),
                    "the face step's obstacles must come in ascending index");
    for (std::vector<double>* v : {&x0, &y0, &z0, &x1, &y1, &z1}) v->clear();
    index.clear();
    num_points = 0;
    int hint = 0;
    for (int i : which) {
      if (BeyondAFace(P, obs, i, margin, &hint)) continue;
      const bool segment = obs.is_segment(i);
      const Vec3& a = segment ? obs.segment(i).a : obs.points[i];
      const Vec3& b = segment ? obs.segment(i).b : obs.points[i];
      x0.push_back(a.x());
      y0.push_back(a.y());
      z0.push_back(a.z());
      x1.push_back(b.x());
      y1.push_back(b.y());
      z1.push_back(b.z());
      index.push_back(i);
      if (!segment) ++num_points;
    }
  }
};

// Positions (into ObstacleArrays) of the obstacles still needing a face, with their keys (the
// squared distance in the ellipsoid's unit-ball coordinates).
struct Survivors {
  std::vector<int> live;
  std::vector<double> key;
  // The position in `live` of the smallest key, ties to the smaller index: the first smallest,
  // as `live` ascends and the arrays hold their obstacles in ascending index (Assign).
  size_t Nearest() const {
    size_t best = 0;
    double best_key = key[live[0]];
    for (size_t j = 1; j < live.size(); ++j) {
      const double kj = key[live[j]];
      if (kj < best_key) {
        best_key = kj;
        best = j;
      }
    }
    return best;
  }
  // Drops the obstacle at position `chosen` and those with min over their ends of n . x - b >=
  // margin, keeping the order of the rest. Without segments only the first ends are read.
  template <bool kSegments>
  void Retire(const ObstacleArrays& o, const Vec3& n, double b, double margin, int chosen) {
    const double nx = n.x(), ny = n.y(), nz = n.z();
    size_t kept = 0;
    for (const int j : live) {
      double lo = nx * o.x0[j] + ny * o.y0[j] + nz * o.z0[j];
      if (kSegments) lo = std::min(lo, nx * o.x1[j] + ny * o.y1[j] + nz * o.z1[j]);
      live[kept] = j;
      kept += static_cast<size_t>(!(lo - b >= margin) & (j != chosen));
    }
    live.resize(kept);
  }
};

// Adds separating faces to `P` for the obstacles of `o` (none `margin` outside P), nearest to
// the ellipsoid first. Returns the number of faces added and sets *next_kept false if a face
// could not keep the next seed.
int AddSeparatingFaces(const Ellipsoid& E, const ObstacleSet& obs, const ObstacleArrays& o,
                       const PlaneContext& ctx, Polytope* P, bool* next_kept, bool* seed_blocked,
                       std::vector<internal::InflationTrace::Face>* faces = nullptr) {
  const Eigen::LLT<Mat3> llt(E.C);
  const Mat3 Q = llt.solve(Mat3::Identity());  // C^-1
  const Mat3 Q2 = Q * Q;
  // The point where an obstacle touches the ellipsoid's level sets first (a segment: its point
  // nearest in the unit-ball metric, closed form; its key is the face step's already).
  auto touch = [&](int i) -> Vec3 {
    if (!obs.is_segment(i)) return obs.points[i];
    double key;
    return SegmentTouch(Q, E.d, obs.segment(i), &key);
  };
  thread_local Survivors remaining;
  const size_t n = o.size();
  remaining.key.resize(n);
  remaining.live.resize(n);
  {
    const PointMetric metric(Q, E.d);
    for (size_t j = 0; j < o.num_points; ++j) {
      remaining.key[j] = metric.Key(o.x0[j], o.y0[j], o.z0[j]);
    }
    const SegmentMetric walls(Q, E.d);
    for (size_t j = o.num_points; j < n; ++j) {
      double t;
      remaining.key[j] = walls.Key(o.x0[j], o.y0[j], o.z0[j], o.x1[j], o.y1[j], o.z1[j], &t);
    }
    std::iota(remaining.live.begin(), remaining.live.end(), 0);
  }
  const double need = ctx.margin + ctx.clearance;
  // The faces go to P together when the step ends (one allocation: adding them one by one
  // reallocated P's face matrix for each, 2% of the inflation); nothing reads P before.
  thread_local std::vector<Vec3> normals;
  thread_local std::vector<double> offsets;
  normals.clear();
  offsets.clear();
  auto finish = [&]() {
    P->AddFaces(normals, offsets);
    return static_cast<int>(normals.size());
  };
  while (!remaining.live.empty()) {
    // Nearest to the ellipsoid first (ties by index); each new face retires the obstacles it
    // separates.
    const int position = remaining.live[remaining.Nearest()];
    const int chosen = o.index[position];
    const Vec3 p = touch(chosen);
    // Normal of the ellipsoid level set through p: C^-2 (p - d).
    Vec3 a = Q2 * (p - E.d);
    if (!(a.norm() > 0.0) || !a.allFinite()) a = (p - ctx.seed);
    if (!(a.norm() > 0.0)) {
      *seed_blocked = true;
      return finish();
    }
    a.normalize();
    if (obs.is_segment(chosen)) {
      if (!SegmentNormal(obs.segment(chosen), p, ctx, need, &a, next_kept)) {
        *seed_blocked = true;
        return finish();
      }
    } else {
      if (!RotateToKeep(&a, p, ctx.seed, need)) {
        *seed_blocked = true;
        return finish();
      }
      if (ctx.keep_next != nullptr && *next_kept && a.dot(p - *ctx.keep_next) < need) {
        Vec3 b = a;
        if (RotateToKeep(&b, p, *ctx.keep_next, need) && b.dot(p - ctx.seed) >= need) {
          a = b;
        } else {
          // The normal from the segment's nearest point to p keeps the whole segment `need`
          // away whenever the segment is free (which keep_next guarantees), so it always works
          // where the smallest rotation does not.
          const Vec3 c = p - ClosestPointOnSegment(p, ctx.seed, *ctx.keep_next);
          if (c.norm() > 0.0 && c.normalized().dot(p - ctx.seed) >= need &&
              c.normalized().dot(p - *ctx.keep_next) >= need) {
            a = c.normalized();
          } else {
            *next_kept = false;
          }
        }
      }
    }
    // The face leaves the obstacle `margin` outside, plus a rounding allowance so that
    // evaluating a . p - b can never come out below margin (a certificate tolerance of 0 then
    // holds).
    const double b =
        obs.Lowest(a, chosen) - ctx.margin -
        8.0 * std::numeric_limits<double>::epsilon() * (obs.L1(chosen) + ctx.margin + 1.0);
    normals.push_back(a);
    offsets.push_back(b);
    if (faces != nullptr) faces->push_back({a, b, remaining.key[position], chosen});
    // Keep the survivors of the new face.
    if (o.any_segment()) {
      remaining.Retire<true>(o, a, b, ctx.margin, position);
    } else {
      remaining.Retire<false>(o, a, b, ctx.margin, position);
    }
  }
  return finish();
}

// True iff the segment meets P grown by `grow` (exact: P clips it to one interval), its faces
// taken from *hint on where given (Polytope::ClipSegment).
bool SegmentMeets(const Polytope& P, const Segment& g, double grow, int* hint = nullptr) {
  double t0, t1;
  return P.ClipSegment(g.a, g.b, &t0, &t1, grow, hint);
}

// The certificate of P against points and segments; the violators (point i as i, segment j as
// points.size() + j) go to *violators where given.
Certificate Check(const Polytope& P, const Points& points, const Segments& segments, double margin,
                  double tolerance, std::vector<int>* violators) {
  Certificate c;
  c.min_point_clearance = std::numeric_limits<double>::infinity();
  const double violating = margin - tolerance;
  int hint = 0;  // the face that last had a point beyond the level: nearby points often share it
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    // Exact where it matters: a value at or above both levels changes neither the minimum nor
    // the count.
    const double v =
        P.SignedViolationBelow(points[i], std::max(c.min_point_clearance, violating), &hint);
    c.min_point_clearance = std::min(c.min_point_clearance, v);
    if (v < violating) {
      ++c.violations;
      if (violators != nullptr) violators->push_back(i);
    }
  }
  hint = 0;
  for (int j = 0; j < static_cast<int>(segments.size()); ++j) {
    if (SegmentMeets(P, segments[j], violating, &hint)) {
      ++c.violations;
      if (violators != nullptr) violators->push_back(static_cast<int>(points.size()) + j);
    }
  }
  c.points_checked = static_cast<int>(points.size());
  c.segments_checked = static_cast<int>(segments.size());
  return c;
}

}  // namespace

void InflationOptions::Validate() const {
  if (max_iterations < 1 || max_iterations > 100) {
    throw OptionError("inflation.max_iterations", std::to_string(max_iterations),
                      "1 <= max_iterations <= 100");
  }
  if (!(volume_growth_tolerance >= 0.0 && volume_growth_tolerance <= 10.0)) {
    throw OptionError("inflation.volume_growth_tolerance", std::to_string(volume_growth_tolerance),
                      "0 <= volume_growth_tolerance <= 10");
  }
  if (!(margin >= 0.0) || !std::isfinite(margin)) {
    throw OptionError("inflation.margin", std::to_string(margin), "margin >= 0 and finite");
  }
  if (!(seed_clearance_fraction > 0.0 && seed_clearance_fraction <= 0.1)) {
    throw OptionError("inflation.seed_clearance_fraction", std::to_string(seed_clearance_fraction),
                      "0 < seed_clearance_fraction <= 0.1");
  }
  if (!(certificate_tolerance >= 0.0) || !std::isfinite(certificate_tolerance)) {
    throw OptionError("inflation.certificate_tolerance", std::to_string(certificate_tolerance),
                      "certificate_tolerance >= 0 and finite");
  }
  mvie.Validate();
  if (!(round_gap_tolerance >= mvie.gap_tolerance && round_gap_tolerance <= 1.0)) {
    throw OptionError("inflation.round_gap_tolerance", std::to_string(round_gap_tolerance),
                      "mvie.gap_tolerance <= round_gap_tolerance <= 1");
  }
}

Certificate CertifyRegion(const Polytope& P, const Points& points, const Segments& segments,
                          double margin, double tolerance) {
  return Check(P, points, segments, margin, tolerance, nullptr);
}

Certificate CertifyRegion(const Polytope& P, const Points& points, double margin,
                          double tolerance) {
  return CertifyRegion(P, points, Segments(), margin, tolerance);
}

InflationResult InflateRegion(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                              const Points& obstacles, const Points& certify_points,
                              const InflationOptions& options) {
  return InflateRegion(seed, next_seed, bounds, obstacles, certify_points, Segments(), options);
}

namespace {

InflationResult Inflate(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                        const Points& obstacles, const Points& certify_points,
                        const Segments& segments, const InflationOptions& options,
                        internal::InflationTrace* trace) {
  options.Validate();
  if (trace != nullptr) *trace = internal::InflationTrace();
  InflationResult result;
  const double bound_slack = -bounds.SignedViolation(seed);
  if (!(bound_slack > 0.0)) {
    throw InputError("InflateRegion: the seed must lie strictly inside its bounds (it is " +
                     std::to_string(-bound_slack) + " outside a face)");
  }

  const SeedClearance lengths(bounds, seed, options);
  const double half_extent = lengths.half_extent, clearance = lengths.clearance;

  // An obstacle within margin of the seed blocks it: no region can both hold the seed and
  // exclude it.
  for (const Vec3& p : certify_points) {
    if (lengths.Blocks(p, seed)) {
      result.status = RegionStatus::kSeedBlocked;
      result.message = "a kept point lies within margin of the seed";
      return result;
    }
  }
  for (const Segment& g : segments) {
    if (lengths.Blocks(g, seed)) {
      result.status = RegionStatus::kSeedBlocked;
      result.message =
          "an obstacle segment (frontier of unknown space) lies within margin of the seed";
      return result;
    }
  }

  // Keep the next seed's segment only where it is free and inside the bounds.
  const Vec3* keep_next = nullptr;
  if (options.keep_seed_segment && next_seed != nullptr &&
      -bounds.SignedViolation(*next_seed) > clearance) {
    if (trace != nullptr) trace->next_candidate = true;
    bool free = true;
    for (const Vec3& p : certify_points) {
      if (lengths.BlocksSegment(p, seed, *next_seed)) {
        free = false;
        break;
      }
    }
    for (size_t i = 0; free && i < segments.size(); ++i) {
      if (lengths.BlocksSegment(segments[i], seed, *next_seed)) free = false;
    }
    if (free) keep_next = next_seed;
    if (trace != nullptr) trace->next_free = free;
  }
  bool next_kept = keep_next != nullptr;
  const PlaneContext ctx{seed, keep_next, options.margin, clearance};

  const ObstacleSet working{obstacles, segments};
  const ObstacleSet checked{certify_points, segments};
  std::vector<int> all(working.size());
  std::iota(all.begin(), all.end(), 0);
  // Every round starts from the bounds, so the obstacles beyond them are dropped once.
  ObstacleArrays round_obstacles;
  round_obstacles.Assign(working, all, bounds, options.margin);
  ObstacleArrays repair_obstacles;

  // IRIS starts from a small ball at the seed: the first round's faces, and the log det its
  // growth is measured from (its ellipsoid solve starts from the faces' Dikin ellipsoid).
  Ellipsoid E;
  E.C = std::min(bound_slack, half_extent) * 1e-3 * Mat3::Identity();
  E.d = seed;
  double log_det = E.LogDet();
  Polytope P = bounds;
  MvieOptions round_mvie = options.mvie;
  round_mvie.gap_tolerance = options.round_gap_tolerance;
  result.status = RegionStatus::kIterationLimit;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    Polytope trial = bounds;
    bool blocked = false;
    // Each iteration rebuilds its faces, so whether they keep the next seed starts afresh.
    next_kept = keep_next != nullptr;
    std::vector<internal::InflationTrace::Face>* faces = nullptr;
    if (trace != nullptr) {
      trace->rounds.push_back({E.C, E.d, {}});
      faces = &trace->rounds.back().faces;
    }
    AddSeparatingFaces(E, working, round_obstacles, ctx, &trial, &next_kept, &blocked, faces);
    result.obstacles_tested += static_cast<long>(round_obstacles.size());
    if (blocked) {
      // Only possible where the seed is within margin of an obstacle: checked above for
      // certify_points and segments; obstacles outside that set can still block.
      result.status = RegionStatus::kSeedBlocked;
      result.message = "an obstacle (point or frontier wall) lies within margin of the seed";
      return result;
    }
    // The first round starts from the faces' own Dikin ellipsoid at the seed (SolveMvie's cold
    // start), which already follows the polytope's shape; a later one from the last round's
    // ellipsoid, which lies inside its faces (made for obstacles beyond it).
    const MvieResult mvie = SolveMvie(trial, seed, round_mvie, iter == 0 ? nullptr : &E);
    result.newton_iterations += mvie.newton_iterations;
    result.iterations = iter + 1;
    P = std::move(trial);
    const double new_log_det = mvie.ellipsoid.LogDet();
    if (!mvie.converged && !std::isfinite(new_log_det)) {
      result.message = "ellipsoid step failed: " + mvie.message;
      break;
    }
    E = mvie.ellipsoid;
    const double growth = new_log_det - log_det;
    log_det = new_log_det;
    if (growth < std::log1p(options.volume_growth_tolerance)) {
      result.status = RegionStatus::kConverged;
      break;
    }
  }
  result.active_points = P.num_faces() - bounds.num_faces();

  // Certify against every obstacle that can reach the region; repair violators with faces of
  // their own (they only shrink the region, so the seed and kept segment stay inside).
  // The pass that finds no violator is the certificate of the final polytope.
  bool certified = false;
  for (int round = 0; round < 8 && !certified; ++round) {
    std::vector<int> violators;
    const Certificate c = Check(P, certify_points, segments, options.margin,
                                options.certificate_tolerance, &violators);
    if (violators.empty()) {
      result.certificate = c;
      certified = true;
      break;
    }
    bool blocked = false;
    const int before = P.num_faces();
    repair_obstacles.Assign(checked, violators, P, options.margin);
    std::vector<internal::InflationTrace::Face>* faces = nullptr;
    if (trace != nullptr) {
      trace->repairs.push_back({E.C, E.d, {}});
      faces = &trace->repairs.back().faces;
    }
    AddSeparatingFaces(E, checked, repair_obstacles, ctx, &P, &next_kept, &blocked, faces);
    result.obstacles_tested += static_cast<long>(violators.size());
    result.repair_faces += P.num_faces() - before;
    if (blocked) {
      result.status = RegionStatus::kSeedBlocked;
      result.message = "a kept point lies within margin of the seed";
      return result;
    }
  }
  if (result.repair_faces > 0 || round_mvie.gap_tolerance > options.mvie.gap_tolerance) {
    // The ellipsoid must be inscribed in the final polytope, and solved to the final tolerance.
    const MvieResult mvie = SolveMvie(P, seed, options.mvie, &E);
    result.newton_iterations += mvie.newton_iterations;
    if (std::isfinite(mvie.ellipsoid.LogDet())) E = mvie.ellipsoid;
  }
  result.polytope = std::move(P);
  result.ellipsoid = E;
  result.contains_next_seed =
      next_seed != nullptr && result.polytope.Contains(*next_seed, 0.0) && next_kept;
  if (!certified) {
    // Repair did not converge in its rounds: report what remains, never hide it.
    result.certificate = CertifyRegion(result.polytope, certify_points, segments, options.margin,
                                       options.certificate_tolerance);
  }
  NAVSPACE_DEMAND(result.polytope.SignedViolation(seed) < 0.0,
                  "the seed must stay strictly inside its region");
  if (trace != nullptr) trace->complete = true;
  return result;
}

}  // namespace

InflationResult InflateRegion(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                              const Points& obstacles, const Points& certify_points,
                              const Segments& segments, const InflationOptions& options) {
  return Inflate(seed, next_seed, bounds, obstacles, certify_points, segments, options, nullptr);
}

namespace internal {

InflationResult InflateRegionTraced(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                                    const Points& obstacles, const Points& certify_points,
                                    const Segments& segments, const InflationOptions& options,
                                    InflationTrace* trace) {
  return Inflate(seed, next_seed, bounds, obstacles, certify_points, segments, options, trace);
}

bool ReplayHolds(const InflationTrace& trace, const InflationResult& result, const Vec3& seed,
                 const Vec3* next_seed, const Polytope& bounds, const InflationChange& change,
                 const InflationOptions& options, Certificate* certificate) {
  if (!trace.complete || result.status == RegionStatus::kSeedBlocked ||
      !result.certificate.certified()) {
    return false;
  }
  // A kept segment that was not free may be free without what left.
  if (trace.next_candidate && !trace.next_free &&
      (!change.removed_certified_points.empty() || change.removed_segments)) {
    return false;
  }
  const bool next_free = trace.next_candidate && trace.next_free && next_seed != nullptr;
  // The run's derived lengths and seed tests, as Inflate has them.
  const SeedClearance lengths(bounds, seed, options);
  const double margin = options.margin;
  const Polytope& P = result.polytope;
  const double violating = margin - options.certificate_tolerance;

  // The seed's checks: no added point or segment may block the seed or the kept segment, or
  // reach into the region.
  for (const Vec3& p : change.added_certified) {
    if (lengths.Blocks(p, seed)) return false;
    if (next_free && lengths.BlocksSegment(p, seed, *next_seed)) return false;
    if (!(P.SignedViolation(p) >= violating)) return false;
  }
  for (const Segment& g : change.added_segments) {
    if (lengths.Blocks(g, seed)) return false;
    if (next_free && lengths.BlocksSegment(g, seed, *next_seed)) return false;
    if (SegmentMeets(P, g, violating)) return false;
  }

  // The rounds: an added obstacle changes nothing iff a face its round made for a strictly
  // nearer obstacle separates it (the face step takes obstacles nearest first, so such a face
  // came before its turn and retired it), or the bounds drop it before the rounds. The keys and
  // the retire test in the face step's arithmetic; a relative allowance makes near-ties fail
  // (conservatively) should a compiler contract the two sites differently.
  constexpr double kKeyAllowance = 1e-12;
  const ObstacleSet added{change.added_obstacles, change.added_segments};
  auto separated = [&](const InflationTrace::Round& round, double key, const Vec3& x0,
                       const Vec3& x1) {
    for (const InflationTrace::Face& face : round.faces) {
      if (!(face.key < key * (1.0 - kKeyAllowance))) return false;  // its turn came first
      const double lo = RetireLow(face.a, x0, x1);
      const double allowance = kKeyAllowance * (std::abs(lo) + std::abs(face.b) + margin);
      if (lo - face.b >= margin + allowance) return true;
    }
    return false;  // it would have been taken after every face
  };
  std::vector<char> live_points(change.added_obstacles.size()),
      live_segments(change.added_segments.size());
  // Dropped before the rounds, as the rounds' obstacle arrays drop them.
  for (size_t i = 0; i < live_points.size(); ++i) {
    live_points[i] = !BeyondAFace(bounds, added, static_cast<int>(i), margin);
  }
  for (size_t i = 0; i < live_segments.size(); ++i) {
    live_segments[i] =
        !BeyondAFace(bounds, added, static_cast<int>(live_points.size() + i), margin);
  }
  auto all_separated = [&](const InflationTrace::Round& round, const Points& points,
                           const std::vector<char>& live_p, const Segments& segments,
                           const std::vector<char>& live_s) {
    const Eigen::LLT<Mat3> llt(round.C);
    const Mat3 Q = llt.solve(Mat3::Identity());
    const PointMetric metric(Q, round.d);
    for (size_t i = 0; i < points.size(); ++i) {
      if (!live_p[i]) continue;
      const Vec3& x = points[i];
      if (!separated(round, metric.Key(x.x(), x.y(), x.z()), x, x)) return false;
    }
    for (size_t i = 0; i < segments.size(); ++i) {
      if (!live_s[i]) continue;
      const Segment& g = segments[i];
      double key = 0.0;
      SegmentTouch(Q, round.d, g, &key);
      if (!separated(round, key, g.a, g.b)) return false;
    }
    return true;
  };
  for (const InflationTrace::Round& round : trace.rounds) {
    if (!all_separated(round, change.added_obstacles, live_points, change.added_segments,
                       live_segments)) {
      return false;
    }
  }
  // The repair: the first pass takes the certified points and segments the rounds' polytope
  // holds (within margin); one it separates stays outside every later pass's polytope, one it
  // does not take stays outside too (passes only add faces).
  const int round_faces = P.num_faces() - result.repair_faces;
  const Polytope rounds_polytope(P.A().topRows(round_faces), P.b().head(round_faces));
  std::vector<char> inside_points(change.added_certified.size()),
      inside_segments(change.added_segments.size());
  bool any_inside = false;
  for (size_t i = 0; i < inside_points.size(); ++i) {
    inside_points[i] = !(rounds_polytope.SignedViolation(change.added_certified[i]) >= violating);
    any_inside |= inside_points[i] != 0;
  }
  for (size_t i = 0; i < inside_segments.size(); ++i) {
    inside_segments[i] = SegmentMeets(rounds_polytope, change.added_segments[i], violating);
    any_inside |= inside_segments[i] != 0;
  }
  if (any_inside) {
    if (trace.repairs.empty()) return false;  // it would have needed a repair pass of its own
    if (!all_separated(trace.repairs.front(), change.added_certified, inside_points,
                       change.added_segments, inside_segments)) {
      return false;
    }
  }

  // The same region: its certificate against the changed inputs.
  Certificate c = result.certificate;
  c.points_checked = change.points_checked;
  c.segments_checked = change.segments_checked;
  bool min_left = false;  // a point that left may have held the smallest clearance
  for (const Vec3& p : change.removed_certified_points) {
    if (!(P.SignedViolation(p) > result.certificate.min_point_clearance)) min_left = true;
  }
  if (min_left) {
    if (!change.min_clearance) return false;
    c.min_point_clearance = change.min_clearance();
  } else {
    for (const Vec3& p : change.added_certified) {
      c.min_point_clearance = std::min(c.min_point_clearance, P.SignedViolation(p));
    }
  }
  *certificate = c;
  return true;
}

}  // namespace internal

const char* ToString(RegionStatus status) {
  switch (status) {
    case RegionStatus::kConverged:
      return "converged";
    case RegionStatus::kIterationLimit:
      return "iteration_limit";
    case RegionStatus::kSeedBlocked:
      return "seed_blocked";
  }
  return "unknown";
}

}  // namespace navspace
