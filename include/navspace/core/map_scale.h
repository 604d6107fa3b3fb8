#pragma once
/// @file
/// The length scales of a map. Every `auto` length of the options is a multiple of one of them
/// (pipeline/options.h, ResolveOptions), so maps without metric scale (monocular SLAM) work.

namespace navspace {

/// Length scales of a map, for the `auto` lengths (maps from monocular SLAM have no metric scale).
struct MapScale {
  /// Median over path samples of the distance to the 10th nearest map point: how close the
  /// nearest structure comes to the path.
  double local = 1.0;
  /// Median over map points of their distance to the path: how far the map spreads around it.
  double spread = 1.0;
  /// The diagonal of the map points' bounding box (at least `local`): no box grows beyond it.
  double extent = 1.0;
  /// Floor to ceiling under the occupied policy, once the vertical structure is estimated: from
  /// the lowest floor to the highest ceiling that points show (a height cap, where no plane was
  /// found, counts only as far as the path's own heights); 0 before and under the free policy.
  double height = 0.0;
};

}  // namespace navspace
