#pragma once
/// @file
/// The pipeline from map points and trajectory to certified free space:
/// filter -> seed -> per seed (k nearest + bounding box) inflate -> mesh -> adjacency.
///
/// Seeds are processed in parallel; the result is identical for any thread count (each seed's
/// computation depends only on the inputs). Each seed works in coordinates centred on itself, so
/// maps far from the origin (offsets of 1e6) lose no accuracy.

#include <string>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/pipeline/options.h"
#include "navspace/pipeline/report.h"

namespace navspace {

/// The coordinates a build supports (InputError beyond, before any work):
/// - the points and the trajectory span at most kMaxMapExtent map units (PCL's filters work
///   in float and square distances);
/// - the local scale (MapScale::local) is at least kMinLocalScale map units (the geometric
///   tolerances are absolute below it: give the coordinates in smaller units);
/// - no coordinate exceeds kMaxCoordinateOverScale times the local scale (beyond it double
///   precision blurs the map's detail by more than 1e-5 of the local scale, and measured region
///   boxes moved by 1e-4 of it at 1e11: subtract an offset);
/// - the trajectory is near the points (its typical distance to them within the points'
///   extent) and has no step longer than the points' extent that is also 100 times its median
///   step (a broken pose).
inline constexpr double kMaxMapExtent = 1e15;
inline constexpr double kMinLocalScale = 1e-6;
inline constexpr double kMaxCoordinateOverScale = 1e10;

/// Runs the pipeline. @throws InputError on empty or non-finite input, observations naming
/// missing poses or points, or when every point is filtered away; OptionError on bad options.
/// A trajectory of one pose gives one seed. Observations (which pose saw which point) serve the
/// occupied policy; without them viewers are inferred.
FreeSpaceMap BuildFreeSpace(const MapPoints& map, const Trajectory& trajectory,
                            const BuildOptions& options = {}, BuildReport* report = nullptr);
/// The same without observations.
FreeSpaceMap BuildFreeSpace(const Points& points, const Trajectory& trajectory,
                            const BuildOptions& options = {}, BuildReport* report = nullptr);

/// The length scales used by the auto options (see MapScale).
/// @throws InputError if there are no points or no poses.
MapScale EstimateScale(const Points& points, const Trajectory& trajectory);

/// The limits above (kMaxMapExtent; kMinLocalScale, kMaxCoordinateOverScale and the
/// trajectory's sanity, given the map's scale): InputError naming the value, the limit and what
/// to do. BuildFreeSpace checks both; EstimateScale checks the extent and the broken poses first
/// (CheckMapExtent), before it samples along the path.
void CheckMapExtent(const Points& points, const Trajectory& trajectory);
void CheckMapScale(const Points& points, const Trajectory& trajectory, const MapScale& scale);

}  // namespace navspace
