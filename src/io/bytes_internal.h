#pragma once
// Reading map points and trajectories from bytes already in memory: what ReadMapPoints and
// ReadTrajectory do for a pipe (read once), and what the fuzzers call. `name` stands for the path:
// it names the source in errors, and its extension or file name decides the format first, as a
// path's would (kAuto).

#include <string>

#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"

namespace navspace::internal {

MapPoints ReadMapPointsFromBytes(const std::string& bytes, const std::string& name,
                                 PointFormat format = PointFormat::kAuto);
Trajectory ReadTrajectoryFromBytes(const std::string& bytes, const std::string& name,
                                   TrajectoryFormat format = TrajectoryFormat::kAuto);

}  // namespace navspace::internal
