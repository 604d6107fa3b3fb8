#include "navspace/seeding/seeds.h"

#include <cmath>

#include "navspace/core/error.h"
#include "core/path_internal.h"

namespace navspace {

std::vector<Seed> PlaceSeeds(const Trajectory& trajectory, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw OptionError("spacing", std::to_string(spacing), "spacing > 0 and finite");
  }
  const Points path = internal::PathPositions(trajectory);
  std::vector<Seed> seeds;
  if (path.empty()) return seeds;
  seeds.push_back({path[0], 0.0});
  double travelled = 0.0;  // arc length at the start of the current segment
  double next = spacing;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    while (next <= travelled + len) {
      const double t = (next - travelled) / len;
      seeds.push_back({path[i] + t * (path[i + 1] - path[i]), next});
      next += spacing;
    }
    travelled += len;
  }
  if (path.size() > 1) {
    const Seed last{path.back(), travelled};
    if (seeds.size() > 1 && travelled - seeds.back().path_length < 0.5 * spacing) {
      seeds.back() = last;
    } else if (travelled - seeds.back().path_length > 0.0) {
      seeds.push_back(last);
    }
  }
  return seeds;
}

}  // namespace navspace
