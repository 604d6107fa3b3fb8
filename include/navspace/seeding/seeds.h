#pragma once
/// @file
/// Seeds along the driven path, every `spacing` of arc length.

#include <vector>

#include "navspace/core/types.h"

namespace navspace {

struct Seed {
  Vec3 position = Vec3::Zero();
  /// Arc length from the start of the path, map units.
  double path_length = 0.0;
};

/// The first pose, then a point every `spacing` of arc length along the polyline through the
/// poses, then the last pose (unless it is within spacing / 2 of the previous seed, in which case
/// it replaces it). A one-pose trajectory gives one seed. @throws OptionError unless spacing > 0
/// and finite.
std::vector<Seed> PlaceSeeds(const Trajectory& trajectory, double spacing);

}  // namespace navspace
