#pragma once
// Private PLY reader behind ReadMapPoints(path, PointFormat::kPly).

#include "navspace/core/types.h"

#include <string>

namespace navspace::internal {

/// The x, y, z of the `vertex` element of an ascii / binary_little_endian / binary_big_endian PLY.
/// Throws InputError naming file and header line for header errors, the body line (ascii) or
/// vertex number (binary) for body errors, truncation, non-finite values and zero vertices.
Points ReadPlyPoints(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
Points ParsePlyPoints(const std::string& text, const std::string& path);

}  // namespace navspace::internal
