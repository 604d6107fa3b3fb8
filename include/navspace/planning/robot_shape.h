#pragma once
/// @file
/// The robot's extent about a state's position, shared by the region checkers (navspace::ompl)
/// and the checker against raw points (navspace::fcl).

#include <cmath>
#include <string>

#include "navspace/core/error.h"
#include "navspace/core/types.h"

namespace navspace::planners {

struct RobotShape {
  enum class Kind { kPoint, kSphere, kBox };
  Kind kind = Kind::kPoint;
  /// kSphere: radius, map units.
  double radius = 0.0;
  /// kBox: half extents along the body axes, map units.
  Vec3 half_extents = Vec3::Zero();

  static RobotShape Point() { return {}; }
  static RobotShape Sphere(double r) { return {Kind::kSphere, r, Vec3::Zero()}; }
  static RobotShape Box(const Vec3& half) { return {Kind::kBox, 0.0, half}; }

  /// Radius of the smallest ball about the position holding the robot in any orientation.
  double BoundingRadius() const {
    return kind == Kind::kSphere ? radius : (kind == Kind::kBox ? half_extents.norm() : 0.0);
  }

  /// Throws OptionError on a negative or non-finite size.
  void Validate() const {
    auto bad = [](double v) { return !(v >= 0.0) || !std::isfinite(v); };
    if (kind == Kind::kSphere && bad(radius)) {
      throw OptionError("robot.radius", std::to_string(radius), "radius >= 0 and finite");
    }
    if (kind == Kind::kBox && (bad(half_extents.x()) || bad(half_extents.y()) || bad(half_extents.z()))) {
      throw OptionError("robot.half_extents",
                        std::to_string(half_extents.x()) + "," + std::to_string(half_extents.y()) +
                            "," + std::to_string(half_extents.z()),
                        "every half extent >= 0 and finite");
    }
  }
};

}  // namespace navspace::planners
