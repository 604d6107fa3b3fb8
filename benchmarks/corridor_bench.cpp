// The corridor trajectory optimizer against the number of regions (5 to 100): our interior
// point method and Ipopt on the same problems, fixed and free durations; and, in the same run,
// the baseline a robot without the optimizer would follow: the region-graph path (straight
// segments through the overlaps' centres) at the limits, stopping at each corner, with a
// jerk-limited trapezoidal acceleration profile whose jerk limit is the optimised trajectory's
// peak jerk. Counters: total time and integrated squared jerk of both, convex solves, iterations,
// the share of each limit the curve reaches (v_use, a_use: the limits hold on the control
// polygon, so below 1 by the hull property's conservativeness), and for free durations the cost
// against Ipopt's on the whole problem (vs_whole, control points and durations together).
//
//   build/benchmarks/bench_corridor --benchmark_counters_tabular=true
//
// The corridors: a random walk of 2 x 1 x 1 boxes turning up to 45 degrees, each box cut by 20
// random planes near its corners (as IRIS regions have tens of faces), consecutive boxes
// overlapping by half a metre. Fixed seed, so every run solves the same problems.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "navspace/trajectory/corridor.h"

namespace {

using navspace::Vec3;
namespace nt = navspace::trajectory;

struct Corridor {
  navspace::FreeSpaceMap map;
  std::vector<int> sequence;
  navspace::Points waypoints;  // start, overlap centres, goal: the region-graph path
};

Corridor MakeCorridor(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Corridor c;
  Vec3 centre = Vec3::Zero();
  double heading = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec3 d(std::cos(heading), std::sin(heading), 0.0), side(-d.y(), d.x(), 0.0),
        up = Vec3::UnitZ();
    const Vec3 half(1.0, 0.5, 0.5);
    navspace::Polytope::MatrixX3 A(26, 3);
    Eigen::VectorXd b(26);
    const Vec3 axes[3] = {d, side, up};
    for (int a = 0; a < 3; ++a) {
      A.row(2 * a) = axes[a].transpose();
      A.row(2 * a + 1) = -axes[a].transpose();
      b(2 * a) = b(2 * a + 1) = half(a);
    }
    for (int f = 6; f < 26; ++f) {
      const Vec3 normal = Vec3(u(rng), u(rng), u(rng)).normalized();
      double support = 0.0;
      for (int a = 0; a < 3; ++a) support += std::abs(normal.dot(axes[a])) * half(a);
      A.row(f) = normal.transpose();
      b(f) = (0.9 + 0.1 * std::abs(u(rng))) * support;
    }
    b += A * centre;
    navspace::Region r;
    r.id = k;
    r.seed = centre;
    r.polytope = navspace::Polytope(A, b);
    for (int i = 0; i < 8; ++i) {
      r.vertices.push_back(centre + (i & 1 ? 1 : -1) * half(0) * d +
                           (i & 2 ? 1 : -1) * half(1) * side + (i & 4 ? 1 : -1) * half(2) * up);
    }
    c.map.regions.push_back(r);
    c.sequence.push_back(k);
    if (k == 0) c.waypoints.push_back(centre);
    const double turn = 0.25 * M_PI * u(rng);
    const Vec3 next_d(std::cos(heading + turn), std::sin(heading + turn), 0.0);
    if (k + 1 < n) c.waypoints.push_back(centre + 0.75 * d);
    centre += 0.75 * d + 0.75 * next_d;
    heading += turn;
  }
  c.waypoints.push_back(c.map.regions.back().seed);
  return c;
}

nt::State At(const Vec3& p) {
  nt::State s;
  s.position = p;
  return s;
}

nt::CorridorOptions Options(nt::CorridorSolver solver) {
  nt::CorridorOptions o;
  o.max_velocity = 1.0;
  o.max_acceleration = 1.0;
  o.solver = solver;
  return o;
}

// Rest-to-rest along a segment of length L with |v| <= V, |a| <= A, |j| <= J (a trapezoidal
// acceleration): the time, and adds the integral of j^2 (J^2 over the four jerk phases).
double SCurve(double L, double V, double A, double J, double* jerk_integral) {
  auto accel_time = [&](double v, double* tj) {  // duration of the speed-up to v, its ramp time
    *tj = v * J >= A * A ? A / J : std::sqrt(v / J);
    return v * J >= A * A ? *tj + v / A : 2.0 * *tj;
  };
  double tj = 0.0;
  const double Ta = accel_time(V, &tj);
  if (L >= V * Ta) {
    *jerk_integral += 4.0 * tj * J * J;
    return Ta + L / V;
  }
  double lo = 0.0, hi = V;  // the peak speed v with v Ta(v) = L
  for (int i = 0; i < 100; ++i) {
    const double v = 0.5 * (lo + hi);
    (v * accel_time(v, &tj) > L ? hi : lo) = v;
  }
  const double t = accel_time(lo, &tj);
  *jerk_integral += 4.0 * tj * J * J;
  return 2.0 * t;
}

void Report(benchmark::State& state, const Corridor& c, const nt::CorridorTrajectory& r,
            const nt::CorridorOptions& o) {
  if (r.status != nt::CorridorStatus::kSolved) {
    state.SkipWithError(r.message.c_str());
    return;
  }
  double peak_jerk = 0.0;
  for (const nt::TrajectorySample& s : nt::SampleTrajectory(r.curve, 0.005)) {
    peak_jerk = std::max(peak_jerk, s.jerk.norm());
  }
  double baseline_time = 0.0, baseline_jerk = 0.0;
  for (size_t k = 0; k + 1 < c.waypoints.size(); ++k) {
    baseline_time += SCurve((c.waypoints[k + 1] - c.waypoints[k]).norm(), o.max_velocity,
                            o.max_acceleration, peak_jerk, &baseline_jerk);
  }
  state.counters["time_s"] = r.duration;
  state.counters["jerk2"] = r.smoothness;
  state.counters["base_time_s"] = baseline_time;
  state.counters["base_jerk2"] = baseline_jerk;
  state.counters["solves"] = r.convex_solves;
  state.counters["iterations"] = r.solver_iterations;
  state.counters["cost"] = r.cost;
  // How much of each limit the curve itself reaches (the limits hold on the control polygon).
  // and of the control polygons (1 where a limit binds).
  double polygon_v = 0.0, polygon_a = 0.0;
  for (const auto& piece : r.curve.pieces) {
    for (const Vec3& v : piece.DerivativeControl(1)) polygon_v = std::max(polygon_v, v.norm());
    for (const Vec3& a : piece.DerivativeControl(2)) polygon_a = std::max(polygon_a, a.norm());
  }
  state.counters["v_use"] = r.peak_speed / o.max_velocity;
  state.counters["a_use"] = r.peak_acceleration / o.max_acceleration;
  state.counters["v_poly"] = polygon_v / o.max_velocity;
  state.counters["a_poly"] = polygon_a / o.max_acceleration;
}

void Run(benchmark::State& state, nt::CorridorSolver solver, bool fixed) {
  const Corridor c = MakeCorridor(static_cast<int>(state.range(0)), 7);
  nt::CorridorOptions o = Options(solver);
  if (fixed) {
    // The durations of a free solve: the same problem the free descent ends with.
    o.durations.clear();
    for (const auto& piece :
         nt::OptimizeCorridor(c.map, c.sequence, At(c.waypoints.front()), At(c.waypoints.back()),
                              Options(nt::CorridorSolver::kBanded))
             .curve.pieces) {
      o.durations.push_back(piece.duration);
    }
  }
  nt::CorridorTrajectory r;
  for (auto _ : state) {
    r = nt::OptimizeCorridor(c.map, c.sequence, At(c.waypoints.front()), At(c.waypoints.back()), o);
    benchmark::DoNotOptimize(r);
  }
  Report(state, c, r, o);
  if (!fixed && solver == nt::CorridorSolver::kBanded && r.status == nt::CorridorStatus::kSolved) {
    // Against Ipopt on the whole problem (control points and durations together), untimed.
    nt::CorridorOptions whole = o;
    whole.solver = nt::CorridorSolver::kIpoptFull;
    const nt::CorridorTrajectory w = nt::OptimizeCorridor(
        c.map, c.sequence, At(c.waypoints.front()), At(c.waypoints.back()), whole);
    if (w.status == nt::CorridorStatus::kSolved) state.counters["vs_whole"] = r.cost / w.cost;
  }
}

void BM_CorridorFixedBanded(benchmark::State& s) { Run(s, nt::CorridorSolver::kBanded, true); }
void BM_CorridorFixedIpopt(benchmark::State& s) { Run(s, nt::CorridorSolver::kIpopt, true); }
void BM_CorridorFreeBanded(benchmark::State& s) { Run(s, nt::CorridorSolver::kBanded, false); }
void BM_CorridorFreeIpopt(benchmark::State& s) { Run(s, nt::CorridorSolver::kIpopt, false); }
void BM_CorridorWholeIpopt(benchmark::State& s) { Run(s, nt::CorridorSolver::kIpoptFull, false); }

// Regions 5 to 100 (Ipopt with free durations to 20: a full run of it takes minutes).
void Regions(benchmark::internal::Benchmark* b) {
  for (const int n : {5, 10, 20, 50, 100}) b->Arg(n);
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_CorridorFixedBanded)->Apply(Regions);
BENCHMARK(BM_CorridorFixedIpopt)->Apply(Regions);
BENCHMARK(BM_CorridorFreeBanded)->Apply(Regions);
BENCHMARK(BM_CorridorFreeIpopt)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_CorridorWholeIpopt)->Apply(Regions)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
