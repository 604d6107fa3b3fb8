#pragma once
/// @file
/// Built-in synthetic worlds: exact geometry, a robot drive through it, and visual-SLAM-like map
/// points with the defects of a real sparse map (depth noise, outliers, barren walls, bad corners,
/// drift). After the square test environment of the reference paper (Chen & Liu, Sec. V-B).
///
/// ## World frame
/// z up, metres, floor at z = 0. The map points and both trajectories are in this frame.
///
/// ## The "square_loop" world (exact; SW outer corner at the origin)
/// ```
///   y
///  10.4 +--------------------------------------+      outer walls: x = 0, x = 10.0,
///       |              area 3                  |                   y = 0, y = 10.4
///   8.7 |    +-------------------------+       |      inner block: x in [1.6, 8.5],
///       |    |        area 7           |       |                   y in [1.6, 8.7]
///       | a4 |a8      (solid)        a6|  a2   |      corridors:   south 1.6 wide, east 1.5,
///       |    |                         |       |                   north 1.7, west 1.6
///       |    |        area 5           |       |      ceiling z = 2.5
///   1.6 |    +-------------------------+       |
///       |  S->          area 1                 |      S: start (2.5, 0.8), heading +x
///     0 +--------------------------------------+
///       0   1.6                       8.5     10.0  x
/// ```
/// Free volume (10.0 * 10.4 - 6.9 * 7.1) * 2.5 = 137.525 m^3. The corridor widths differ on
/// purpose (the paper's environment was asymmetric to avoid false loop closures).
/// Walls (free space on the left of a -> b), area, band depth (half the corridor width):
///   1 outer (0,0)->(10,0) 0.8       5 inner (8.5,1.6)->(1.6,1.6) 0.8
///   2 outer (10,0)->(10,10.4) 0.75  6 inner (8.5,8.7)->(8.5,1.6) 0.75
///   3 outer (10,10.4)->(0,10.4) 0.85 7 inner (1.6,8.7)->(8.5,8.7) 0.85
///   4 outer (0,10.4)->(0,0) 0.8     8 inner (1.6,1.6)->(1.6,8.7) 0.8
/// Walls are numbered so that wall index i (0-based) has area i + 1.
/// Barren stretches (full height; wall index: t range from a): 0: [3.5, 5.0], 1: [5.5, 6.9],
/// 2: [4.0, 5.4], 5: [2.5, 4.0], 6: [3.0, 4.4], 7: [2.0, 3.4]. Posters (t range x z range):
/// 0: [6, 7] x [0.3, 1.5], 1: [3.4, 4.4] x [0.4, 1.4], 3: [4, 5.2] x [0.2, 1.2],
/// 4: [2, 3] x [0, 1], 7: [4, 5] x [0.5, 1.8]. Both are also in SyntheticWorld.
///
/// ## The "two_loops" world (exact; SW outer corner at the origin)
/// Two corridor loops around two solid blocks in a figure eight: loop A (south-west) and loop B
/// (north-east) share a four-way crossing where four corridors meet, and B's north corridor runs
/// through a 4 x 4 m room. Schematic (not to scale; a<i> = area i):
/// ```
///   y                                 room (4 x 4 m)
///   15.1                             +----a7-----+
///                                    a8          a6
///   14.0                    +--a9----+           +--a5---+
///   13.1                    |   B north corridor, lap    |
///   12.2                    a10  +a23+           +a19+   a4
///                           |    |   a22       a20   |   |
///   11.1                    |    a24 +----a21----+  a18  |
///                           |    |      block B      |   |
///    7.0 +-------a11--------+    +-------a17---------+   |
///   6.15 |                    X crossing                 |
///    5.3 a12  +-----a15-----+    +----------a3-----------+
///        |    a16  block A  a14  a2
///    1.5 |    +-----a13-----+    |
///        |  S->                  |
///      0 +----------a1-----------+
///        0    1.6           6.4  8.0 9.4        13.4 14.5 16.0  x
/// ```
/// Outer boundary (one polygon, counter-clockwise): (0,0) (8,0) (8,5.3) (16,5.3) (16,14)
/// (13.4,14) (13.4,15.1) (9.4,15.1) (9.4,14) (6.4,14) (6.4,7) (0,7): the union of loop A's
/// rectangle [0, 8] x [0, 7], loop B's rectangle [6.4, 16] x [5.3, 14] and the room's north part
/// [9.4, 13.4] x [14, 15.1]. Block A: [1.6, 6.4] x [1.5, 5.3]. Block B: [8, 14.5] x [7, 12.2]
/// minus the room's notch [9.4, 13.4] x [11.1, 12.2] (vertices (8,7) (14.5,7) (14.5,12.2)
/// (13.4,12.2) (13.4,11.1) (9.4,11.1) (9.4,12.2) (8,12.2)). Crossing: [6.4, 8] x [5.3, 7].
/// Room: [9.4, 13.4] x [11.1, 15.1], centred on B's north corridor centreline y = 13.1.
/// Corridors (width, centreline): A south 1.5, y = 0.75; A west 1.6, x = 0.8; A east and B west
/// 1.6, x = 7.2 (one straight corridor through the crossing); A north and B south 1.7, y = 6.15
/// (likewise); B east 1.5, x = 15.25; B north 1.8, y = 13.1. Ceiling z = 2.5.
/// Free area 141.2 - 18.24 - 29.4 = 93.56 m^2, free volume 233.9 m^3.
/// Walls (free space on the left of a -> b), 24 in all, wall index i (0-based) has area i + 1:
/// outer walls counter-clockwise from the origin, then each block's walls counter-clockwise
/// from its south wall. Band depth: half the corridor width; 2.0 (half the room) for the room's
/// walls.
///   1 outer (0,0)->(8,0) 0.75 A south      13 block A (6.4,1.5)->(1.6,1.5) 0.75 south
///   2 outer (8,0)->(8,5.3) 0.8 A east      14 block A (6.4,5.3)->(6.4,1.5) 0.8 east
///   3 outer (8,5.3)->(16,5.3) 0.85 B south 15 block A (1.6,5.3)->(6.4,5.3) 0.85 north
///   4 outer (16,5.3)->(16,14) 0.75 B east  16 block A (1.6,1.5)->(1.6,5.3) 0.8 west
///   5 outer (16,14)->(13.4,14) 0.9 B north 17 block B (14.5,7)->(8,7) 0.85 south
///   6 outer (13.4,14)->(13.4,15.1) 2 room  18 block B (14.5,12.2)->(14.5,7) 0.75 east
///   7 outer (13.4,15.1)->(9.4,15.1) 2 room 19 block B (13.4,12.2)->(14.5,12.2) 0.9 north
///   8 outer (9.4,15.1)->(9.4,14) 2 room    20 block B (13.4,11.1)->(13.4,12.2) 2 room
///   9 outer (9.4,14)->(6.4,14) 0.9 B north 21 block B (9.4,11.1)->(13.4,11.1) 2 room south
///  10 outer (6.4,14)->(6.4,7) 0.8 B west   22 block B (9.4,12.2)->(9.4,11.1) 2 room
///  11 outer (6.4,7)->(0,7) 0.85 A north    23 block B (8,12.2)->(9.4,12.2) 0.9 north
///  12 outer (0,7)->(0,0) 0.8 A west        24 block B (8,7)->(8,12.2) 0.8 west
/// Barren stretches (full height; wall index: t range from a): 2: [2.5, 4.0], 3: [3.5, 5.0],
/// 9: [3.5, 5.0], 10: [1.8, 3.3], 12: [1.7, 3.1], 16: [3.0, 4.5], 23: [1.5, 3.0]. Posters:
/// 0: [3.4, 4.4] x [0.3, 1.5], 1: [3.2, 4.2] x [0.4, 1.4], 11: [3.2, 3.9] x [0.2, 1.2],
/// 15: [1.6, 2.3] x [0, 1], 17: [2.0, 3.0] x [0.5, 1.8]. All at least 2.4 m from every turn.
/// The drive (a figure eight, closed): from S = (2.5, 0.75) heading +x along A south, left at
/// (7.2, 0.75), north along x = 7.2 straight through the crossing, right at (7.2, 13.1), east to
/// the room, where it laps the room clockwise on the square [10.3, 12.5] x [12.0, 14.2] (0.9 m
/// off the room's walls; waypoints (10.3,13.1) (10.3,14.2) (12.5,14.2) (12.5,12.0) (10.3,12.0)
/// (10.3,13.1), entering heading east, leaving heading east), east to (15.25, 13.1), right, south
/// along B east, right at (15.25, 6.15), west along y = 6.15 straight through the crossing
/// (the path crosses itself there), left at (0.8, 6.15), south, left at (0.8, 0.75), back to S.
/// 12 turns (the lap's entry and exit corner counts once in `turns`); the whole room lies in
/// corner zones. Centreline length 62.4 m, driven 59.82 m with turn radius 0.5, 400 poses. Loop A
/// is driven counter-clockwise, loop B and the lap clockwise: total heading change -2 pi. Options:
/// SquareLoopOptions (same model; turn_radius at most 0.55 here).
///
/// ## The drive
/// Square loop: counter-clockwise along the corridor centrelines (y = 0.8, x = 9.25, y = 9.55,
/// x = 0.8) from S. In both worlds the corners are rounded with radius `turn_radius` and the drive
/// returns to S: the last pose repeats the first (loop closed). Poses every ~`pose_spacing` of arc
/// length at `speed`, camera at `camera_height`; L below is the drive's length.
///
/// ## Camera frame
/// As ORB-SLAM: z forward (along the motion), x right, y down. `Pose::orientation` rotates camera
/// vectors into the world: for heading yaw psi, its columns are x_c = (sin psi, -cos psi, 0),
/// y_c = (0, 0, -1), z_c = (cos psi, sin psi, 0). A pinhole camera sees p iff its depth z_c lies in
/// [min_depth, max_depth] and |x_c / z_c| <= tan_half_fov_x, |y_c / z_c| <= tan_half_fov_y.
///
/// ## Map points (deterministic given `seed`)
/// - Surface points: candidates drawn uniformly on the walls (`wall_density` per m^2, times
///   `textured_multiplier` on the poster patches `textured`, zero on the barren stretches
///   `barren`), the floor and the ceiling (their densities), kept with the corner factor below;
///   a candidate that no pose sees (in view and unoccluded) is dropped.
/// - Each kept point is generated from one pose that sees it (chosen with weight 1/range, range r
///   = distance from the camera centre) and displaced along that viewing ray by N(0, sigma) with
///   sigma = (depth_noise_a + depth_noise_b * r^2) * k, plus lateral N(0, lateral_noise * r * k)
///   in both perpendicular directions (k = 1 away from corners). The standard normals are
///   truncated at 3; the measured range is kept >= r / 2.
/// - Corners (camera turning): within `corner_zone_radius` of a turn centre (`turns`), the keep
///   probability is multiplied by `corner_density_factor` and k = `corner_noise_factor`; between
///   1x and 2x that radius both blend linearly to 1 (no effect beyond 2x).
/// - Far outliers (`far_outlier_fraction` of all points): a visible surface point's ray with its
///   range multiplied by U[1.3, 3.0], redrawn until it lies outside the true free space.
/// - Misleading points (`misleading_fraction` of all points): inside the true free space at a 3-D
///   distance in [misleading_min_distance, misleading_max_distance] from the true path (polyline
///   of camera centres), seen by a pose 0.5-4.5 m earlier along the path. With the defaults about
///   40% lie within 0.3 m of the path, inside a typical robot radius: trajectory-aware filters
///   must remove them. (The band holds for the true positions; like every point they carry the
///   drift of the pose that saw them, so against the drifted path it may shift by a few cm.)
/// - Drift: a translation d(s) = drift_max * sin(pi s / L) * u, u = (2, 1.5, 0.25)/|.|, s the arc
///   length of the generating pose, L the loop length, added to the points and to the estimated
///   trajectory (zero at start and end, as after a loop closure). Orientations are not drifted.
/// - Observations: the generating pose first, then the poses within `observation_window` indices
///   that see the point (surface points: the true point, in view and unoccluded; outliers: in
///   view) and have the measured point at depth >= 0.1 in the estimated trajectory (at most
///   `max_observations_per_point` in all, nearest indices first).
/// - Points are ordered by generating pose (as a SLAM map creates them), kinds interleaved.
/// Random numbers: std::mt19937_64 with distributions implemented here (Box-Muller normals), so
/// results do not depend on the standard library's distributions.

#include <cstdint>
#include <string>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/world/ground_truth.h"

namespace navspace {

/// What a map point of a synthetic world really is.
enum class PointKind : int {
  kSurface = 0,     ///< A true surface point plus depth noise and drift.
  kFarOutlier = 1,  ///< A gross depth error: outside the free space, beyond the surface.
  kMisleading = 2,  ///< A false point inside the free space near the path.
};
const char* ToString(PointKind kind);

/// A rectangle on a wall: wall-local coordinate t in [t0, t1] (metres from the wall's `a` towards
/// `b`) and height z in [z0, z1].
struct WallPatch {
  int wall = 0;  ///< Index into GroundTruth::walls.
  double t0 = 0.0, t1 = 0.0;
  double z0 = 0.0, z1 = 0.0;
};

struct SyntheticWorld {
  /// Measured points (noise, outliers, drift) and which pose saw which point. Observation pose
  /// indices refer to `trajectory` (and `true_trajectory`, which has the same length).
  MapPoints map;
  /// The estimated (drifted) trajectory, orientations as described in the file comment.
  Trajectory trajectory;
  /// The exact drive, same length and time stamps as `trajectory`.
  Trajectory true_trajectory;
  GroundTruth truth;
  /// Per point: its kind.
  std::vector<PointKind> point_kind;
  /// Per point: the exact position before noise and drift (the true surface point for surface
  /// points; the undrifted outlier position for the others).
  Points true_points;
  /// Texture: full-height stretches with no features, and dense poster patches.
  std::vector<WallPatch> barren;
  std::vector<WallPatch> textured;
  /// x-y centres of the turns (corridor centreline corners); the corner zones are around them.
  std::vector<Vec2> turns;
};

/// Options of the square loop world. Every length in metres.
struct SquareLoopOptions {
  std::uint64_t seed = 1;
  /// Arc length between poses, (0, 0.5]; adjusted down so the loop splits evenly.
  double pose_spacing = 0.15;
  /// Robot speed for time stamps, m/s, > 0.
  double speed = 0.5;
  /// Camera height above the floor, (0.05, 2.45).
  double camera_height = 0.35;
  /// Radius of the rounded corners of the drive, [0, 0.7].
  double turn_radius = 0.5;
  /// Surface candidate densities, points per m^2, >= 0.
  double wall_density = 30.0;
  double floor_density = 10.0;
  double ceiling_density = 3.0;
  /// Density multiplier on poster patches, >= 1.
  double textured_multiplier = 4.0;
  /// If false, no barren stretches (every wall textured).
  bool barren_stretches = true;
  /// Keep-probability factor in corner zones, (0, 1].
  double corner_density_factor = 0.35;
  /// Noise multiplier in corner zones, >= 1.
  double corner_noise_factor = 2.5;
  /// Radius of the full corner effect around each turn centre, > 0.
  double corner_zone_radius = 1.2;
  /// Depth noise sigma = a + b * depth^2: a in metres >= 0, b in 1/m >= 0.
  double depth_noise_a = 0.01;
  double depth_noise_b = 0.005;
  /// Lateral noise, radians (sigma = lateral_noise * depth), >= 0.
  double lateral_noise = 0.002;
  /// Camera depth range, 0 < min_depth < max_depth.
  double min_depth = 0.3;
  double max_depth = 7.0;
  /// Field of view as tangents of the half angles, > 0.
  double tan_half_fov_x = 1.0;
  double tan_half_fov_y = 0.75;
  /// Shares of all points, each in [0, 0.5), sum < 0.9.
  double far_outlier_fraction = 0.10;
  double misleading_fraction = 0.03;
  /// Distance band of misleading points from the true path, 0 < min < max <= 0.75.
  double misleading_min_distance = 0.1;
  double misleading_max_distance = 0.6;
  /// Largest drift offset, >= 0.
  double drift_max = 0.15;
  /// Observation window in pose indices, >= 0, and cap per point, >= 1.
  int observation_window = 12;
  int max_observations_per_point = 8;

  /// Throws OptionError ("SquareLoopOptions.FIELD = VALUE. Violated constraint: RULE").
  void Validate() const;
};

/// The square corridor loop described in the file comment. Deterministic given the options.
/// About 4,650 points with the defaults (3,550 on walls, 410 floor, 90 ceiling, 10% far outliers,
/// 3% misleading), 225 poses. Throws OptionError on invalid options, or where the misleading
/// points cannot be placed in view with the given camera options.
SyntheticWorld MakeSquareLoopWorld(const SquareLoopOptions& options = {});

/// The two-loop world with a room described in the file comment, with the square loop's point
/// model (same options and defaults; the geometry and the drive are fixed). About 6,250 points
/// with the defaults (4,700 on walls, 620 floor, 140 ceiling, 10% far outliers, 3% misleading),
/// 400 poses. Throws OptionError on invalid options (also turn_radius > 0.55,
/// which the lap in the room does not allow).
SyntheticWorld MakeTwoLoopsWorld(const SquareLoopOptions& options = {});

/// The "high_hall" world: the two_loops world with its room a hall 1.5 times as high as the
/// corridors (ceiling 3.75 m over [9.4, 13.4] x [11.1, 15.1], a GroundTruth ceiling zone; the
/// steps down to 2.5 m stand over the corridor's openings at x = 9.4 and x = 13.4). Same drive,
/// point model and options; the room's walls reach up to 3.75 m, the steps carry wall points,
/// the hall's ceiling is textured (beams and lights: 6 times the ceiling density), and a camera
/// sees the hall's upper part only through the openings' clear height and from across the hall.
/// Free volume 233.9 + 16 x 1.25 = 253.9 m^3.
SyntheticWorld MakeHighHallWorld(const SquareLoopOptions& options = {});

/// The world in another map frame, x_map = map_from_world * x_world (a rigid motion): the map
/// points, both trajectories (positions and orientations) and the true points move; the truth
/// stays in the world frame and records the motion (GroundTruth::map_from_world, composed with
/// any it had), so evaluation still compares like with like. `barren`, `textured` and `turns`
/// stay in the world frame. Throws OptionError if map_from_world is not rigid.
SyntheticWorld InMapFrame(SyntheticWorld world, const Eigen::Isometry3d& map_from_world);

/// The turn a visual SLAM system gives the world: y down (world z becomes map -y, world x stays
/// map x), the origin at the first camera of the estimated trajectory.
Eigen::Isometry3d YDownMapFrame(const SyntheticWorld& world);

/// Names accepted by MakeBuiltInWorld: {"square_loop", "two_loops", "high_hall"}.
std::vector<std::string> BuiltInWorldNames();

/// The named world with default options and the given seed. Throws OptionError for an unknown
/// name, listing the known ones.
SyntheticWorld MakeBuiltInWorld(const std::string& name, std::uint64_t seed = 1);

}  // namespace navspace
