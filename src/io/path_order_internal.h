#pragma once
// Ordering unordered camera centres (BAL) along the path they were taken on. Shared by the BAL
// trajectory reader and the BAL map-point reader so that observation pose indices and the
// trajectory agree.

#include "navspace/core/types.h"

#include <vector>

namespace navspace::internal {

/// Length of the open polyline centres[order[0]], centres[order[1]], ...
double PathLength(const Points& centres, const std::vector<int>& order);

/// A permutation `order` (order[k] = index into `centres` of the k-th pose along the path).
/// Two candidates, the shorter open path wins (ties: the first):
///  1. sort by projection onto the principal axis of the centres (PCA), which is optimal for
///     the straight streets of BAL's Ladybug sequences and insensitive to clusters of
///     near-coincident rig cameras;
///  2. a greedy nearest-neighbour chain started at one end of the longest path through the
///     Euclidean minimum spanning tree of the centres (an end of the path, also where it curves
///     back on itself), improved by 2-opt moves on the open path (passes until no gain); it
///     follows curved, U-shaped and nearly closed paths that PCA folds. Skipped above
///     kMaxTwoOptSize centres (O(n^2) per pass).
/// Finally the order is reversed if needed so that order.front() < order.back() (the direction
/// of travel is unknowable from centres alone; this makes it deterministic).
/// Deterministic for a given input.
std::vector<int> OrderAlongPath(const Points& centres);

inline constexpr int kMaxTwoOptSize = 3000;

}  // namespace navspace::internal
