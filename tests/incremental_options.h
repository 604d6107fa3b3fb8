#pragma once
// The options the incremental tests build the square loop with: every length given (nothing is
// taken from the data), and up, floor and ceiling fixed: estimated afresh from each step they
// would move a little and touch every region (still equal to the batch build, but nothing could
// be reused).

#include "navspace/pipeline/options.h"

namespace navspace::test {

inline BuildOptions SquareLoopIncrementalOptions() {
  BuildOptions o;
  o.seed_spacing = 0.6;
  o.box_half_extent = 1.8;
  o.filters.trajectory_distance = 3.0;
  o.filters.swept_radius = 0.15;
  o.observed_free.cell_size = 0.15;
  o.observed_free.max_range = 5.0;
  o.vertical.up = Vec3::UnitZ();
  o.vertical.floor_height = 0.0;
  o.vertical.ceiling_height = 2.5;
  return o;
}

}  // namespace navspace::test
