#pragma once
// The statistical filter's k + 1 nearest distances on surfaces, from a uniform grid: where a
// map's points lie on surfaces (a stereo or depth camera's), a point's neighbours all lie in
// the 27 cells around its own, and scanning those few dozen candidates side by side costs a
// third of a kd-tree search. Where they do not (sparse points noisy in all three dimensions), a
// block holds hundreds and the kd-tree is faster: such points are left to it.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace navspace::internal {

/// How the grid pass went: the points it settled and those it left to the kd-tree.
struct GridNearestReport {
  size_t settled = 0;
  size_t left = 0;
  double cell = 0.0;  // the cell's edge (0: no grid was built)
};

/// For each point i of `cloud` whose `width` smallest squared distances to the cloud's points
/// (itself included, ascending, in nanoflann's float arithmetic: TreeSquaredDistance) the grid
/// can settle, writes them to nearest[i * width, (i + 1) * width) and sets settled[i] = 1;
/// leaves both as they are for the others. Exact: a point is settled only where every point
/// outside its block lies, in that arithmetic, no nearer than the block's width-th smallest, so
/// the values are a brute force's to the bit (ties change which point, not the value).
/// `settled` must hold cloud.size() zeros.
GridNearestReport GridNearest(const std::vector<Eigen::Vector3f>& cloud, size_t width,
                              int num_threads, float* nearest, std::vector<char>* settled);

}  // namespace navspace::internal
