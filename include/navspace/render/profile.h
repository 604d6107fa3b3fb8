#pragma once
/// @file
/// Curves against time as one SVG, a panel per curve, each with its limit drawn as a dashed line
/// (a trajectory's speed and acceleration against their limits).

#include <string>
#include <vector>

namespace navspace {

struct ProfileCurve {
  /// Panel title and the unit of the values, e.g. "speed", "map units/s".
  std::string name, unit;
  /// One value per time of RenderProfileSvg's `times`.
  std::vector<double> values;
  /// Drawn as a dashed red line where > 0.
  double limit = 0.0;
};

/// @param times ascending, seconds; every curve has as many values. Empty input gives an SVG
///        that says so.
std::string RenderProfileSvg(const std::string& title, const std::vector<double>& times,
                             const std::vector<ProfileCurve>& curves, int width_px = 900);

}  // namespace navspace
