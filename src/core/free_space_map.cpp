#include "navspace/free_space_map.h"

namespace navspace {

const char* ToString(RegionStatus status) {
  switch (status) {
    case RegionStatus::kConverged: return "converged";
    case RegionStatus::kIterationLimit: return "iteration_limit";
    case RegionStatus::kSeedBlocked: return "seed_blocked";
  }
  return "unknown";
}

}  // namespace navspace
