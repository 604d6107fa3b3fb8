// The build options: their rules (Validate) and the unknown-space policy's names.
#include "navspace/pipeline/build.h"

#include <cmath>
#include <string>

#include "navspace/core/error.h"

namespace navspace {

void BuildOptions::Validate() const {
  filters.Validate();
  inflation.Validate();
  vertical.Validate();
  observed_free.Validate();
  if (seed_spacing && (!(*seed_spacing > 0.0) || !std::isfinite(*seed_spacing))) {
    throw OptionError("seed_spacing", std::to_string(*seed_spacing),
                      "seed_spacing > 0 and finite, or auto");
  }
  if (box_half_extent && (!(*box_half_extent > 0.0) || !std::isfinite(*box_half_extent))) {
    throw OptionError("box_half_extent", std::to_string(*box_half_extent),
                      "box_half_extent > 0 and finite, or auto");
  }
  if (k_nearest < 1 || k_nearest > 1000000) {
    throw OptionError("k_nearest", std::to_string(k_nearest), "1 <= k_nearest <= 1000000");
  }
  if (num_threads < 0 || num_threads > 1024) {
    throw OptionError("num_threads", std::to_string(num_threads), "0 <= num_threads <= 1024");
  }
  if (max_seeds < 1 || max_seeds > 10000000) {
    throw OptionError("max_seeds", std::to_string(max_seeds), "1 <= max_seeds <= 10000000");
  }
}

const char* ToString(UnknownPolicy policy) {
  return policy == UnknownPolicy::kOccupied ? "occupied" : "free";
}

UnknownPolicy ParseUnknownPolicy(const std::string& name) {
  if (name == "free") return UnknownPolicy::kFree;
  if (name == "occupied") return UnknownPolicy::kOccupied;
  throw OptionError("unknown", name, "one of: free, occupied");
}

}  // namespace navspace
