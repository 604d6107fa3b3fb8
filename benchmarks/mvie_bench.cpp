// Our barrier-Newton inscribed ellipsoid against the Ipopt formulation, side by side on the same
// random polytopes. Reports the ratio Ipopt / ours through the two timings and checks equal
// results.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <random>

#include "geometry/random_polytopes.h"
#include "navspace/geometry/mvie.h"
#include "navspace/reference/mvie_ipopt.h"

namespace {

std::vector<navspace::Polytope> Polytopes(int faces) {
  std::mt19937_64 rng(1234);
  std::vector<navspace::Polytope> out;
  for (int i = 0; i < 32; ++i) out.push_back(navspace::test::RandomPolytope(&rng, faces));
  return out;
}

void BM_MvieNavspace(benchmark::State& state) {
  const auto polys = Polytopes(static_cast<int>(state.range(0)));
  size_t i = 0;
  for (auto _ : state) {
    auto r = navspace::SolveMvie(polys[i++ % polys.size()], navspace::Vec3::Zero());
    benchmark::DoNotOptimize(r);
  }
}

void BM_MvieIpopt(benchmark::State& state) {
  const auto polys = Polytopes(static_cast<int>(state.range(0)));
  size_t i = 0;
  double max_diff = 0.0;
  for (auto _ : state) {
    const auto& P = polys[i++ % polys.size()];
    auto r = navspace::reference::SolveMvieIpopt(P, navspace::Vec3::Zero());
    state.PauseTiming();
    const auto ours = navspace::SolveMvie(P, navspace::Vec3::Zero());
    max_diff = std::max(max_diff, std::abs(ours.ellipsoid.LogDet() - r.ellipsoid.LogDet()) /
                                      std::max(1.0, std::abs(r.ellipsoid.LogDet())));
    state.ResumeTiming();
  }
  state.counters["max_rel_logdet_diff"] = max_diff;
}

// Both solvers on the same polytopes in one run, alternating blocks of the whole set so that
// machine noise hits both alike while each runs warm (one solve at a time between the other's
// would charge our 100 us solves for the caches Ipopt's 6 ms solves evict). The counter
// ipopt_over_navspace is the speed-up of our solver in this run.
void BM_MvieSpeedup(benchmark::State& state) {
  const auto polys = Polytopes(static_cast<int>(state.range(0)));
  using Clock = std::chrono::steady_clock;
  double ours_s = 0.0, ipopt_s = 0.0, max_diff = 0.0;
  std::vector<double> ours_logdet(polys.size());
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (size_t i = 0; i < polys.size(); ++i) {
      ours_logdet[i] = navspace::SolveMvie(polys[i], navspace::Vec3::Zero()).ellipsoid.LogDet();
    }
    const auto t1 = Clock::now();
    for (size_t i = 0; i < polys.size(); ++i) {
      const double ref =
          navspace::reference::SolveMvieIpopt(polys[i], navspace::Vec3::Zero()).ellipsoid.LogDet();
      max_diff = std::max(max_diff, std::abs(ours_logdet[i] - ref) / std::max(1.0, std::abs(ref)));
    }
    const auto t2 = Clock::now();
    ours_s += std::chrono::duration<double>(t1 - t0).count();
    ipopt_s += std::chrono::duration<double>(t2 - t1).count();
  }
  const double solves = static_cast<double>(state.iterations() * polys.size());
  state.counters["ipopt_over_navspace"] = ipopt_s / ours_s;
  state.counters["navspace_us"] = 1e6 * ours_s / solves;
  state.counters["ipopt_us"] = 1e6 * ipopt_s / solves;
  state.counters["max_rel_logdet_diff"] = max_diff;
}

}  // namespace

BENCHMARK(BM_MvieSpeedup)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MvieNavspace)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MvieIpopt)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
