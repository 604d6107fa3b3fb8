#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "navspace/carving/observed_free.h"

namespace navspace::internal {

class OccupiedCells;  // the carve's occupied cells (observed_free.cpp)

/// What a carve with the input's own observations traced, per kept point, kept by a live map so
/// that the next carve traces again only the points whose rays can have changed. A point's rays
/// depend on its position, its viewers and their positions, the frame (origin, up, cell, the
/// floor-to-ceiling cell range) and the stop options; an unblocked ray on no cell that became
/// occupied (it crosses none of the new cells' columns), a blocked one on an occupied cell it
/// walked (the first, when it was traced) staying occupied. Where all of that held, the point's
/// columns are the last carve's.
/// Carves with inferred viewers keep nothing (a new pose can change any point's viewers).
struct CarveState {
  using Cell = std::array<long long, 3>;
  struct Mark {
    long long column;
    int viewers[2];  // up to two different viewpoints of the point's rays through the column
  };
  struct Entry {
    Vec3 x = Vec3::Zero();
    int rays = 0, blocked = 0, too_short = 0;
    // [begin, end) into the arrays below: the viewers as the rays came, the columns the point
    // marks (between floor and ceiling), the columns its unblocked rays cross outside that range,
    // and an occupied cell each blocked ray walked into (its first when traced).
    std::uint32_t viewers[2] = {0, 0}, marks[2] = {0, 0}, outside[2] = {0, 0}, blockers[2] = {0, 0};
  };
  bool valid = false;
  Vec3 origin = Vec3::Zero(), up = Vec3::Zero();
  double cell = 0.0, min_stop = 0.0, max_range = 0.0, noise_sigmas = 0.0,
         relative_depth_noise = 0.0;
  long long z_lo = 0, z_hi = 0;
  Points cameras;                                 // every pose's position
  std::shared_ptr<const OccupiedCells> occupied;  // the cells that held a kept point
  std::vector<int> entry_of;  // per input point: its entry, -1 if it was not kept
  std::vector<Entry> entries;
  std::vector<int> viewers;
  std::vector<Mark> marks;
  std::vector<long long> outside;
  std::vector<Cell> blockers;
  /// The call that wrote this state: kept points whose columns it took from the last state, and
  /// those it traced.
  int reused = 0, traced = 0;
};

/// BuildObservedFree; where `after` is given and the map has observations, `after` describes the
/// carve afterwards, and `before` (optional: a state such a call wrote for a map whose points and
/// poses this one's extend or move) spares tracing again what cannot have changed. The same
/// result either way.
ObservedFreeMap BuildObservedFree(const MapPoints& map, const std::vector<int>& kept,
                                  const Trajectory& trajectory, const VerticalEstimate& vertical,
                                  const MapScale& scale, const ObservedFreeOptions& options,
                                  ObservedFreeReport* report, const CarveState* before,
                                  CarveState* after);

}  // namespace navspace::internal
