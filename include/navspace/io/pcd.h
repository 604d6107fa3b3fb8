#pragma once
/// @file
/// Writing point clouds as PCD (PCL's format), so clouds open in pcl_viewer and PCL tools.

#include <string>

#include "navspace/core/types.h"

namespace navspace {

/// Writes `pts` as an ASCII PCD v0.7 file with fields x y z of type double (F 8), round-trip
/// precision, through an atomic file. @throws InputError naming the path if it cannot be written
/// or a point is not finite.
void WritePcdPoints(const std::string& path, const Points& pts);

}  // namespace navspace
