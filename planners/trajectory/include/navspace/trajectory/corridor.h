#pragma once
/// @file
/// A smooth, timed trajectory through a sequence of overlapping regions that stays inside them
/// with certainty.
///
/// ## Formulation
/// One Bezier piece per region of the sequence, of degree n = 2c + 1 for continuity C^c
/// (c = 2: quintic, the default; up to c = 4). Every control point of piece k lies in region k
/// eroded by the robot radius, so by convexity the whole piece does: containment is hard, never
/// a sampled penalty, and junctions lie in the overlaps. At each junction the derivatives up to
/// order c agree; the first piece starts at the start state (position, velocity, acceleration),
/// the last ends at the goal state. The cost is
///   J = sum_k integral |p^(3)(t)|^2 dt  +  time_weight * sum_k T_k
/// (the snap, order 4, with `cost_order` = 4). Velocity and acceleration limits hold on the
/// derivative control points, |n (P_{i+1} - P_i)| / T <= max_velocity and
/// |n (n-1) (P_{i+2} - 2 P_{i+1} + P_i)| / T^2 <= max_acceleration: by the hull property
/// |v(t)| and |a(t)| stay below them at every t. This is conservative: the control polygon's
/// largest norm exceeds the curve's. Measured on bench_corridor's corridors (v_use, v_poly,
/// a_use, a_poly): where the speed limit binds (its polygon at the limit) the curve reaches
/// 99.95-100% of it, as cruising pieces have nearly collinear, evenly spaced control points; the
/// acceleration's polygon peaks 17-23% above the curve's own peak (the curve reaches 81-85% of
/// the polygon's bound). CorridorTrajectory::peak_speed and peak_acceleration report the curve's
/// peaks for each result.
///
/// ## Solving
/// For fixed durations the problem is convex (a quadratic cost, linear containment and continuity,
/// convex quadratic limits). Our own primal-dual interior point method solves it by default
/// (CorridorSolver::kBanded): ordered piece by piece, its KKT matrix is a band two pieces wide,
/// factorised in O(pieces); checked against Ipopt on the same problems (equal optima to 1e-6),
/// which remains available (kIpopt) and takes over a first solve ours does not finish. The
/// durations are chosen by quasi-Newton descent (BFGS) on log T_k, each step solving the convex
/// problem again, warm-started from the last accepted solution and its multipliers; the gradient
/// comes from the convex problem's multipliers (envelope theorem), so no duration enters a
/// nonconvex constraint and the solver never leaves a convex problem. Checked against Ipopt on the
/// whole nonconvex problem (kIpoptFull: control points and log-durations together, exact Hessian)
/// from the same start: within 0.05% of its cost on corridors of 5 to 100 regions, within 1.1% on
/// the hardest test case (moving ends, high time weight). The start is the rest-to-rest
/// trajectory along the straight segments between the overlaps' centres, which always meets the
/// limits; with moving ends the end pieces are shortened until the control points their states
/// fix lie in their regions.
///
/// ## Certainty
/// Both solvers stop within a tolerance of the constraints; so the regions are eroded by a further
/// `safety` (1e-6 of the corridor's size by default) during the solve and every control point is
/// checked exactly afterwards against the regions eroded by the robot radius, the limits and the
/// continuity. A result that fails the check is not returned: the status says why.
///
/// Thread safety: OptimizeCorridor keeps no state; concurrent calls are safe.

#include <optional>
#include <string>
#include <vector>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/trajectory/bezier.h"

namespace navspace::trajectory {

/// Position, velocity and acceleration at one time.
struct State {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 acceleration = Vec3::Zero();
};

/// The solver of the convex problems.
enum class CorridorSolver {
  kBanded,  ///< Our interior point method on the KKT system's band (the default).
  kIpopt,   ///< Ipopt with MUMPS, exact derivatives: the reference.
  /// Free durations: Ipopt on the whole problem, control points and log-durations together
  /// (nonconvex, exact Hessian, every face), from the same start; the reference for the time
  /// allocation, seconds where the descent takes milliseconds. Fixed durations: as kIpopt.
  kIpoptFull,
};

struct CorridorOptions {
  /// Continuity order c at the junctions, 2..4; the pieces have degree 2c + 1.
  int continuity = 2;
  /// The derivative whose squared integral is minimised: 3 (jerk) or 4 (snap, needs
  /// continuity >= 3).
  int cost_order = 3;
  /// Limits, map units per second (squared). > 0 and finite.
  double max_velocity = 1.0;
  double max_acceleration = 1.0;
  /// Weight of the total time in the cost (>= 0; 0 with free durations lets the solver slow down
  /// until the jerk vanishes: it stops at max_time_iterations).
  double time_weight = 1.0;
  /// The regions are eroded by this (map units, >= 0): a sphere of this radius about the
  /// trajectory stays inside.
  double robot_radius = 0.0;
  /// Durations of the pieces, seconds, one per region (each > 0): fixed, no time allocation.
  /// Empty: the durations are optimised.
  std::vector<double> durations;
  /// Descent steps on the durations, >= 0 (0: the start's durations, solved once).
  int max_time_iterations = 40;
  /// Relative decrease of the cost below which the time allocation stops, (0, 1).
  double time_tolerance = 1e-4;
  /// Further erosion during the solve, map units; nullopt: 1e-6 of the corridor's size. >= 0.
  std::optional<double> safety;
  CorridorSolver solver = CorridorSolver::kBanded;
  /// Throws OptionError naming the field, value and rule.
  void Validate() const;
};

enum class CorridorStatus {
  kSolved,
  kEmptySequence,   ///< No region given.
  kBadRegion,       ///< A region index out of range, or a region empty once eroded.
  kStartOutside,    ///< The start is not inside the first region (eroded).
  kGoalOutside,     ///< The goal is not inside the last region (eroded).
  kMissingOverlap,  ///< Two consecutive regions do not overlap (once eroded).
  kInfeasible,      ///< No trajectory meets the limits and boundary states.
  kSolverFailed,    ///< The solver stopped without an answer that passes the exact check.
};
const char* ToString(CorridorStatus status);

struct CorridorTrajectory {
  CorridorStatus status = CorridorStatus::kSolverFailed;
  /// Why, for every status but kSolved.
  std::string message;
  /// The trajectory (empty unless kSolved): pieces in the order of the sequence.
  PiecewiseBezier curve;
  /// J, its smoothness part (integral of the squared jerk or snap), the total time.
  double cost = 0.0;
  double smoothness = 0.0;
  double duration = 0.0;
  /// Largest |v| and |a| over a dense sampling (8 samples per degree per piece), below the limits.
  double peak_speed = 0.0;
  double peak_acceleration = 0.0;
  /// Convex solves (one per accepted or rejected duration step, and one more per round that
  /// added faces back), solver iterations over all, and solves Ipopt took over.
  int convex_solves = 0;
  int solver_iterations = 0;
  int ipopt_fallbacks = 0;
  double solve_s = 0.0;
};

/// @param sequence indices into map.regions, consecutive ones overlapping (RegionGraph::Plan's
///        regions).
/// Never throws for an infeasible request: the status says what is wrong. @throws OptionError on
/// invalid options.
CorridorTrajectory OptimizeCorridor(const FreeSpaceMap& map, const std::vector<int>& sequence,
                                    const State& start, const State& goal,
                                    const CorridorOptions& options = {});

/// The default speed limit (map units/s) and acceleration limit (map units/s^2) of `navspace plan
/// --optimize`: twice the median smallest semi-axis of the regions' inscribed ellipsoids, so a
/// robot crosses a typical region in about a second (2 for a map without regions).
double AutoLimit(const FreeSpaceMap& map);

/// Samples of a trajectory: time, position, velocity, acceleration, jerk.
struct TrajectorySample {
  double t = 0.0;
  Vec3 position, velocity, acceleration, jerk;
};
/// Every `dt` seconds from 0 to the end (the end included). @pre dt > 0.
std::vector<TrajectorySample> SampleTrajectory(const PiecewiseBezier& curve, double dt);

}  // namespace navspace::trajectory
