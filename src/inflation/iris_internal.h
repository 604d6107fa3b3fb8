#pragma once
// What a live map needs of an inflation to keep it when its evidence grows: the faces each IRIS
// round chose, and a test that new obstacles would not have changed a single one of them.

#include <functional>
#include <vector>

#include "navspace/inflation/iris.h"

namespace navspace::internal {

/// The choices of one InflateRegion run, round by round, in its own coordinates.
struct InflationTrace {
  /// A separating face in the order the round added it: normal, offset, the squared distance
  /// (in the round's ellipsoid metric) of the obstacle it was made for, and that obstacle (point
  /// i of `obstacles` as i, segment j as obstacles.size() + j).
  struct Face {
    Vec3 a = Vec3::Zero();
    double b = 0.0;
    double key = 0.0;
    int obstacle = 0;
  };
  /// The ellipsoid a round measured obstacles by, and its faces.
  struct Round {
    Mat3 C = Mat3::Identity();
    Vec3 d = Vec3::Zero();
    std::vector<Face> faces;
  };
  std::vector<Round> rounds;
  /// The repair passes after the rounds (each for the points and segments the certificate found
  /// inside, in the last round's ellipsoid), their faces' obstacles numbered as in
  /// `certify_points` (then segments).
  std::vector<Round> repairs;
  /// The segment to the next seed was a candidate (kept, given, inside the bounds), and free.
  bool next_candidate = false;
  bool next_free = false;
  /// The run ended in a region (not a blocked seed): only then is there anything to replay.
  bool complete = false;
};

/// InflateRegion, recording its choices in *trace.
InflationResult InflateRegionTraced(const Vec3& seed, const Vec3* next_seed, const Polytope& bounds,
                                    const Points& obstacles, const Points& certify_points,
                                    const Segments& segments, const InflationOptions& options,
                                    InflationTrace* trace);

/// How the inputs of a traced run changed, in its coordinates. Removed obstacles must not be
/// among those any face was made for (the caller checks: an obstacle no face was made for was
/// separated by an earlier face, and its absence changes nothing).
struct InflationChange {
  /// Points that joined `obstacles` (the k nearest the rounds read).
  Points added_obstacles;
  /// Points that joined `certify_points`.
  Points added_certified;
  /// Segments that joined `segments` (both read them).
  Segments added_segments;
  /// Whether any segment left `segments`.
  bool removed_segments = false;
  /// Sizes of the new `certify_points` and `segments`.
  int points_checked = 0;
  int segments_checked = 0;
  /// The certificate's smallest clearance over the new `certify_points`, computed from them all:
  /// called only where a removed point may have held the old minimum.
  std::function<double()> min_clearance;
  /// The points that left `certify_points`.
  Points removed_certified_points;
};

/// True iff InflateRegion on the changed inputs returns `result` again, face for face and bit
/// for bit: every added obstacle lies beyond the bounds or beyond a face its round added before
/// it would have been reached (strictly nearer in that round's metric), none blocks the seed or
/// the kept segment, and every added point and segment the certificate would find inside the
/// rounds' polytope is separated the same way by the first repair pass. Then *certificate is
/// the result's certificate against the changed inputs. False, conservatively, on ties, on a
/// run that ended uncertified, and where the kept segment was not free and anything was
/// removed.
bool ReplayHolds(const InflationTrace& trace, const InflationResult& result, const Vec3& seed,
                 const Vec3* next_seed, const Polytope& bounds, const InflationChange& change,
                 const InflationOptions& options, Certificate* certificate);

}  // namespace navspace::internal
