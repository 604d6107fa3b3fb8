#pragma once
/// @file
/// IRIS region inflation among point obstacles (Deits & Tedrake 2015, specialised to points as in
/// FIRI): alternate
///   (a) separating planes in closed form: map the obstacle points into the unit-ball coordinates
///       of the current ellipsoid, take the nearest, add the plane tangent to the ellipsoid's
///       level set through it (moved inward by `margin`), drop the points it separates, repeat;
///   (b) the maximum-volume ellipsoid inscribed in the resulting polytope (geometry/mvie.h),
/// until the ellipsoid's volume grows by less than `volume_growth_tolerance` or
/// `max_iterations` is reached.
/// The seed always stays strictly inside: a plane that would cut it is rotated about its
/// touching point (the point stays excluded). Where the segment to the next seed is free, it is
/// kept inside the same way, so consecutive regions overlap by construction.
/// Afterwards the region is certified against `certify_points` (every kept point that can reach
/// it); any violator gets a plane of its own (certify-and-repair), so the returned polytope holds
/// no point within `margin` - `certificate_tolerance` of its inside.

#include <optional>
#include <string>

#include "navspace/core/types.h"
#include "navspace/geometry/mvie.h"
#include "navspace/geometry/polytope.h"

namespace navspace {

/// How the growth of one region ended.
enum class RegionStatus {
  kConverged,       ///< Volume growth fell below the threshold.
  kIterationLimit,  ///< Stopped at max_iterations; the region is still valid and certified.
  kSeedBlocked,     ///< A kept point lies within `margin` of the seed: no region can hold the seed.
};
const char* ToString(RegionStatus status);

/// Result of checking one region against every kept point (and, later, other obstacles).
struct Certificate {
  /// Kept points checked (all those in the region's bounding box; the others are outside it).
  int points_checked = 0;
  /// Obstacle segments checked (the frontier walls of unknown space that can reach the region).
  int segments_checked = 0;
  /// Points inside the region grown by (margin - tolerance), and segments meeting it: each one
  /// is a bug, never silent.
  int violations = 0;
  /// min over checked points of max_i (a_i . p - b_i): the distance by which the nearest point
  /// stays outside a face plane. At least `margin - tolerance` when certified.
  double min_point_clearance = 0.0;
  bool certified() const { return violations == 0; }
};

struct InflationOptions {
  /// IRIS iterations (plane step + ellipsoid step). [1, 100].
  int max_iterations = 8;
  /// Stop when the ellipsoid volume grows by less than this fraction. [0, 10].
  double volume_growth_tolerance = 0.02;
  /// Every kept point stays at least this far outside every region (map units, >= 0): for a
  /// robot of radius r, margin = r makes the region a set of safe centre positions.
  double margin = 0.0;
  /// Keep the segment to the next seed inside where it is free (FIRI). Off: seed only.
  bool keep_seed_segment = true;
  /// Distance the seed (and next seed) keep from every face, as a fraction of the bounding box
  /// half-extent: keeps them strictly inside. (0, 0.1].
  double seed_clearance_fraction = 1e-4;
  /// Points within margin - certificate_tolerance count as violations (map units, >= 0).
  double certificate_tolerance = 1e-9;
  /// Gap tolerance (absolute, on log det) of the ellipsoid step inside the rounds. A round's
  /// ellipsoid only places the next round's faces, which are tangent to its level sets: they
  /// depend on its centre and shape, not on its scale. A looser solve stays further from the
  /// faces, which biases the regions a little: on the built-in world 0.2 instead of 0.01 saves a
  /// quarter of the inflation time and loses half a point of coverage. The loop's growth test
  /// compares these loose log dets, so keep it below log(1 + volume_growth_tolerance) (0.0198
  /// by default) for the test to measure growth rather than solver error. The returned
  /// ellipsoid is polished to `mvie.gap_tolerance`. [mvie.gap_tolerance, 1].
  double round_gap_tolerance = 0.01;
  /// The ellipsoid step: its gap tolerance (absolute, on log det) is the returned ellipsoid's,
  /// looser by default than the solver's own (the ellipsoid is a region's summary, not a
  /// certificate); its Newton step limit holds for every solve, the rounds' included.
  MvieOptions mvie = DefaultMvie();
  static MvieOptions DefaultMvie() {
    MvieOptions o;
    o.gap_tolerance = 1e-3;
    return o;
  }
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

struct InflationResult {
  Polytope polytope;
  Ellipsoid ellipsoid;
  RegionStatus status = RegionStatus::kConverged;
  int iterations = 0;
  bool contains_next_seed = false;
  /// Obstacles (points or segments) that produced at least one face.
  int active_points = 0;
  /// Faces added by certify-and-repair (points among certify_points that the k nearest missed).
  int repair_faces = 0;
  /// The work it took: Newton steps of every ellipsoid solve, and obstacles (points and
  /// segments) tested for a separating face, summed over the rounds and the repair.
  int newton_iterations = 0;
  long obstacles_tested = 0;
  Certificate certificate;
  std::string message;
};

/// Grows one region.
/// @param seed the seed; strictly inside `bounds` (InputError otherwise).
/// @param next_seed the next seed along the path, or nullptr for the last one.
/// @param bounds the bounding box (or any bounded polytope) the region stays in.
/// @param obstacles the points the inflation works with (typically the seed's k nearest).
/// @param certify_points every kept point that can lie in `bounds`; the region is certified and
///        repaired against these. May alias `obstacles`.
/// @throws InputError for a seed not strictly inside `bounds`, OptionError for invalid options.
InflationResult InflateRegion(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                              const Points& obstacles, const Points& certify_points,
                              const InflationOptions& options = {});

/// As above, with obstacle segments besides the points (the frontier walls of unknown space).
/// A segment is one obstacle: its touching point is its point nearest the ellipsoid (in the
/// ellipsoid's metric, closed form), its face keeps the whole segment `margin` outside, and the
/// certificate checks the whole segment exactly (convexity: the polytope clips a segment to one
/// interval). Every segment is used in the inflation and in the certificate.
InflationResult InflateRegion(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                              const Points& obstacles, const Points& certify_points,
                              const Segments& segments, const InflationOptions& options = {});

/// Checks P against points: how many lie inside P grown by `margin - tolerance` and the
/// smallest clearance max_i(a_i . p - b_i).
Certificate CertifyRegion(const Polytope& P, const Points& points, double margin, double tolerance);

/// As above, and counts as violations the segments that meet P grown by `margin - tolerance`
/// (checked exactly over the whole segment).
Certificate CertifyRegion(const Polytope& P, const Points& points, const Segments& segments,
                          double margin, double tolerance);

}  // namespace navspace
