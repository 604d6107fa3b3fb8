#pragma once
/// @file
/// The robot's extent about a state's position, shared by the region checkers (navspace::ompl)
/// and the checker against raw points (navspace::fcl).

#include <cmath>
#include <string>

#include "navspace/core/error.h"
#include "navspace/core/types.h"

namespace navspace {

struct RobotShape {
  enum class Kind { kPoint, kSphere, kBox, kCapsule };
  Kind kind = Kind::kPoint;
  /// kSphere, kCapsule: radius, map units.
  double radius = 0.0;
  /// kBox: half extents along the body axes, map units.
  Vec3 half_extents = Vec3::Zero();
  /// kCapsule: half the length of its axis, the body z axis, map units.
  double half_length = 0.0;

  static RobotShape Point() { return {}; }
  static RobotShape Sphere(double r) { return {Kind::kSphere, r, Vec3::Zero(), 0.0}; }
  static RobotShape Box(const Vec3& half) { return {Kind::kBox, 0.0, half, 0.0}; }
  static RobotShape Capsule(double r, double half_len) {
    return {Kind::kCapsule, r, Vec3::Zero(), half_len};
  }

  /// Radius of the smallest ball about the position holding the robot in any orientation.
  double BoundingRadius() const {
    switch (kind) {
      case Kind::kSphere:
        return radius;
      case Kind::kBox:
        return half_extents.norm();
      case Kind::kCapsule:
        return radius + half_length;
      case Kind::kPoint:
        break;
    }
    return 0.0;
  }

  /// Throws OptionError on a negative or non-finite size.
  void Validate() const {
    auto bad = [](double v) { return !(v >= 0.0) || !std::isfinite(v); };
    if (kind == Kind::kCapsule && bad(half_length)) {
      throw OptionError("robot.half_length", std::to_string(half_length),
                        "half_length >= 0 and finite");
    }
    if ((kind == Kind::kSphere || kind == Kind::kCapsule) && bad(radius)) {
      throw OptionError("robot.radius", std::to_string(radius), "radius >= 0 and finite");
    }
    if (kind == Kind::kBox &&
        (bad(half_extents.x()) || bad(half_extents.y()) || bad(half_extents.z()))) {
      throw OptionError("robot.half_extents",
                        std::to_string(half_extents.x()) + "," + std::to_string(half_extents.y()) +
                            "," + std::to_string(half_extents.z()),
                        "every half extent >= 0 and finite");
    }
  }
};

}  // namespace navspace
