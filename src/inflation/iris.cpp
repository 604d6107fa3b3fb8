#include "navspace/inflation/iris.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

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
  const Vec3 d = q - p;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((x - p).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p + t * d - x).squaredNorm();
}

struct PlaneContext {
  const Vec3& seed;
  const Vec3* keep_next;  // nullptr where the segment is not kept
  double margin;
  double clearance;
};

// Adds separating faces to `P` for the points of `points` (selected by `candidates`) that are not
// yet `margin` outside it, nearest to the ellipsoid first. Returns the number of faces added and
// sets *next_kept false if a face could not keep the next seed.
int AddSeparatingFaces(const Ellipsoid& E, const Points& points, const std::vector<int>& candidates,
                       const PlaneContext& ctx, Polytope* P, bool* next_kept, bool* seed_blocked) {
  // Only points not yet `margin` outside the current faces need a face.
  const Eigen::LLT<Mat3> llt(E.C);
  const Mat3 Q = llt.solve(Mat3::Identity());  // C^-1
  const Mat3 Q2 = Q * Q;
  // Remaining points with their squared distance in the ellipsoid's unit-ball coordinates.
  struct Item {
    double key;
    int index;
  };
  std::vector<Item> remaining;
  remaining.reserve(candidates.size());
  for (int i : candidates) {
    if (P->SignedViolation(points[i]) >= ctx.margin) continue;
    remaining.push_back({(Q * (points[i] - E.d)).squaredNorm(), i});
  }
  // Nearest to the ellipsoid first (ties by index); each new face retires the points it
  // separates. The next point is the nearest survivor, found while filtering, so no sort.
  auto before = [](const Item& x, const Item& y) {
    return x.key < y.key || (x.key == y.key && x.index < y.index);
  };
  size_t best = 0;
  for (size_t j = 1; j < remaining.size(); ++j) {
    if (before(remaining[j], remaining[best])) best = j;
  }
  int added = 0;
  const double need = ctx.margin + ctx.clearance;
  while (!remaining.empty()) {
    const Vec3 p = points[remaining[best].index];
    // Normal of the ellipsoid level set through p: C^-2 (p - d).
    Vec3 a = Q2 * (p - E.d);
    if (!(a.norm() > 0.0) || !a.allFinite()) a = (p - ctx.seed);
    if (!(a.norm() > 0.0)) {
      *seed_blocked = true;
      return added;
    }
    a.normalize();
    if (!RotateToKeep(&a, p, ctx.seed, need)) {
      *seed_blocked = true;
      return added;
    }
    if (ctx.keep_next != nullptr && *next_kept && a.dot(p - *ctx.keep_next) < need) {
      Vec3 b = a;
      if (RotateToKeep(&b, p, *ctx.keep_next, need) && b.dot(p - ctx.seed) >= need) {
        a = b;
      } else {
        // The normal from the segment's nearest point to p keeps the whole segment `need`
        // away whenever the segment is free (which keep_next guarantees), so it always works
        // where the smallest rotation does not.
        const Vec3 d = *ctx.keep_next - ctx.seed;
        const double len2 = d.squaredNorm();
        const double tt = len2 > 0.0 ? std::clamp((p - ctx.seed).dot(d) / len2, 0.0, 1.0) : 0.0;
        const Vec3 c = p - (ctx.seed + tt * d);
        if (c.norm() > 0.0 && c.normalized().dot(p - ctx.seed) >= need &&
            c.normalized().dot(p - *ctx.keep_next) >= need) {
          a = c.normalized();
        } else {
          *next_kept = false;
        }
      }
    }
    // The face leaves p `margin` outside, plus a rounding allowance so that evaluating
    // a . p - b can never come out below margin (a certificate tolerance of 0 then holds).
    const double b = a.dot(p) - ctx.margin -
                     8.0 * std::numeric_limits<double>::epsilon() *
                         (p.cwiseAbs().sum() + ctx.margin + 1.0);
    P->AddFace(a, b);
    ++added;
    // Keep the survivors of the new face, tracking the nearest of them.
    const int chosen = remaining[best].index;
    size_t kept = 0;
    best = 0;
    for (const Item& item : remaining) {
      if (item.index == chosen || a.dot(points[item.index]) - b >= ctx.margin) continue;
      remaining[kept] = item;
      if (kept == 0 || before(item, remaining[best])) best = kept;
      ++kept;
    }
    remaining.resize(kept);
  }
  return added;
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
}

Certificate CertifyRegion(const Polytope& P, const Points& points, double margin, double tolerance) {
  Certificate c;
  c.min_point_clearance = std::numeric_limits<double>::infinity();
  for (const Vec3& p : points) {
    const double v = P.SignedViolation(p);
    ++c.points_checked;
    c.min_point_clearance = std::min(c.min_point_clearance, v);
    if (v < margin - tolerance) ++c.violations;
  }
  return c;
}

InflationResult InflateRegion(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                              const Points& obstacles, const Points& certify_points,
                              const InflationOptions& options) {
  InflationResult result;
  const double bound_slack = -bounds.SignedViolation(seed);
  NAVSPACE_DEMAND(bound_slack > 0.0, "the seed must be strictly inside its bounding box");

  // Scale of the problem: the largest distance from the seed to a bounding face.
  double half_extent = 0.0;
  for (int i = 0; i < bounds.num_faces(); ++i) {
    half_extent = std::max(half_extent, bounds.b()(i) - bounds.A().row(i).dot(seed));
  }
  const double clearance = options.seed_clearance_fraction * half_extent;
  const double need = options.margin + clearance;

  // A point within margin of the seed blocks it: no region can both hold the seed and exclude it.
  for (const Vec3& p : certify_points) {
    if ((p - seed).norm() <= need) {
      result.status = RegionStatus::kSeedBlocked;
      result.message = "a kept point lies within margin of the seed";
      return result;
    }
  }

  // Keep the next seed's segment only where it is free and inside the bounds.
  const Vec3* keep_next = nullptr;
  if (options.keep_seed_segment && next_seed != nullptr &&
      -bounds.SignedViolation(*next_seed) > clearance) {
    bool free = true;
    for (const Vec3& p : certify_points) {
      if (SquaredDistanceToSegment(p, seed, *next_seed) <= need * need * (1.0 + 1e-9) + 1e-300) {
        free = false;
        break;
      }
    }
    if (free) keep_next = next_seed;
  }
  bool next_kept = keep_next != nullptr;
  const PlaneContext ctx{seed, keep_next, options.margin, clearance};

  std::vector<int> all(obstacles.size());
  std::iota(all.begin(), all.end(), 0);

  // IRIS starts from a small ball at the seed.
  Ellipsoid E;
  E.C = std::min(bound_slack, half_extent) * 1e-3 * Mat3::Identity();
  E.d = seed;
  double log_det = E.LogDet();
  Polytope P = bounds;
  result.status = RegionStatus::kIterationLimit;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    Polytope trial = bounds;
    bool blocked = false;
    // Each iteration rebuilds its faces, so whether they keep the next seed starts afresh.
    next_kept = keep_next != nullptr;
    AddSeparatingFaces(E, obstacles, all, ctx, &trial, &next_kept, &blocked);
    if (blocked) {
      // Only possible where the seed is within margin of a point: checked above for
      // certify_points; obstacles outside that set can still block.
      result.status = RegionStatus::kSeedBlocked;
      result.message = "an obstacle point lies within margin of the seed";
      return result;
    }
    const MvieResult mvie = SolveMvie(trial, seed, options.mvie, &E);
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

  // Certify against every point that can reach the region; repair violators with faces of their
  // own (they only shrink the region, so the seed and kept segment stay inside).
  // The pass that finds no violator is the certificate of the final polytope.
  bool certified = false;
  for (int round = 0; round < 8 && !certified; ++round) {
    std::vector<int> violators;
    Certificate c;
    c.min_point_clearance = std::numeric_limits<double>::infinity();
    for (int i = 0; i < static_cast<int>(certify_points.size()); ++i) {
      const double v = P.SignedViolation(certify_points[i]);
      c.min_point_clearance = std::min(c.min_point_clearance, v);
      if (v < options.margin - options.certificate_tolerance) violators.push_back(i);
    }
    c.points_checked = static_cast<int>(certify_points.size());
    if (violators.empty()) {
      result.certificate = c;
      certified = true;
      break;
    }
    bool blocked = false;
    const int before = P.num_faces();
    AddSeparatingFaces(E, certify_points, violators, ctx, &P, &next_kept, &blocked);
    result.repair_faces += P.num_faces() - before;
    if (blocked) {
      result.status = RegionStatus::kSeedBlocked;
      result.message = "a kept point lies within margin of the seed";
      return result;
    }
  }
  if (result.repair_faces > 0) {
    // The ellipsoid must be inscribed in the final polytope.
    const MvieResult mvie = SolveMvie(P, seed, options.mvie, &E);
    if (std::isfinite(mvie.ellipsoid.LogDet())) E = mvie.ellipsoid;
  }
  result.polytope = std::move(P);
  result.ellipsoid = E;
  result.contains_next_seed =
      next_seed != nullptr && result.polytope.Contains(*next_seed, 0.0) && next_kept;
  if (!certified) {
    // Repair did not converge in its rounds: report what remains, never hide it.
    result.certificate = CertifyRegion(result.polytope, certify_points, options.margin,
                                       options.certificate_tolerance);
  }
  NAVSPACE_DEMAND(result.polytope.SignedViolation(seed) < 0.0,
                  "the seed must stay strictly inside its region");
  return result;
}

}  // namespace navspace
