// The seeds solved in parallel (each a function of its own problem, so the result is the same
// for any thread count), and their regions numbered into the map.
#include "pipeline/pipeline_internal.h"

namespace navspace::internal {

std::vector<SeedOutcome> SolveSeedsInParallel(const std::vector<SeedProblem>& problems,
                                              const std::vector<Seed>& seeds, const Points& points,
                                              const Segments& walls, const std::vector<char>& todo,
                                              int k_nearest, double h,
                                              const InflationOptions& options, int num_threads,
                                              std::vector<SeedOutcome> outcomes, bool trace) {
  outcomes.resize(problems.size());
  ParallelFor(problems.size(), num_threads, [&](size_t s) {
    if (todo[s])
      outcomes[s] = SolveSeed(problems[s], seeds[s], points, walls, k_nearest, h, options, trace);
  });
  return outcomes;
}

void AssembleMap(const std::vector<SeedOutcome>& outcomes, FreeSpaceMap* map, BuildReport* report) {
  map->regions.clear();
  report->blocked.clear();
  report->blocked_reasons.clear();
  report->certified_regions = 0;
  report->certificate_violations = 0;
  report->height_limit_faces = 0;
  for (size_t s = 0; s < outcomes.size(); ++s) {
    if (outcomes[s].status == RegionStatus::kSeedBlocked) {
      report->blocked.push_back(static_cast<int>(s));
      ++report->blocked_reasons[outcomes[s].message];
      continue;
    }
    Region region = outcomes[s].region;
    region.id = static_cast<int>(map->regions.size());
    report->certified_regions += region.certificate.certified();
    report->certificate_violations += region.certificate.violations;
    report->height_limit_faces += outcomes[s].height_faces;
    map->regions.push_back(std::move(region));
  }
  report->seeds = static_cast<int>(outcomes.size());
  report->blocked_seeds = static_cast<int>(report->blocked.size());
  report->regions = static_cast<int>(map->regions.size());
}

}  // namespace navspace::internal
