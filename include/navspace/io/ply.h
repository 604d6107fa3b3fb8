#pragma once
/// @file
/// PLY writers for point clouds and triangle meshes, in the map frame and units of the input.
/// Coordinates are written as `double` properties so that maps far from the origin (UTM
/// coordinates, offsets of 1e6) keep their precision; CloudCompare, MeshLab, Open3D and PCL read
/// double vertices. Binary output is binary_little_endian on every host. Colours are `uchar`
/// properties red, green, blue. Files are written through AtomicFile: a failed call leaves no
/// file that looks finished.
///
/// Errors: throws InputError naming the path if a colour array's size differs from the point
/// count, a coordinate is NaN or Inf (the readers would reject the file) or a triangle index is
/// out of range; OutputError if the file cannot be written.

#include "navspace/core/types.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace navspace {

/// Writes `pts` as a PLY vertex element (x, y, z double; red, green, blue uchar if `colors` is
/// given, one per point). `binary` = false writes ascii, each double in its shortest text that
/// reads back bit for bit.
/// An empty `pts` writes a valid file with zero vertices.
void WritePlyPoints(const std::string& path, const Points& pts,
                    const std::vector<std::array<uint8_t, 3>>* colors = nullptr,
                    bool binary = true);

/// Writes a binary little-endian triangle mesh: vertex element (x, y, z double, optional colours)
/// and face element (`property list uchar int vertex_indices`, counter-clockwise as given).
/// Every index must be in [0, vertices.size()).
void WritePlyMesh(const std::string& path, const Points& vertices,
                  const std::vector<std::array<int, 3>>& triangles,
                  const std::vector<std::array<uint8_t, 3>>* vertex_colors = nullptr);

}  // namespace navspace
