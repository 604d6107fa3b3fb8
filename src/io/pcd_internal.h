#pragma once
// Private PCD reader behind ReadMapPoints(path, PointFormat::kPcd). Its implementation is the only
// translation unit of io/ that includes PCL, so PCL's templates stay out of the others.

#include "navspace/core/types.h"

#include <cstddef>
#include <string>

namespace navspace::internal {

struct PcdReadResult {
  Points points;
  /// Points dropped because a coordinate was NaN (PCL's "no return" in organised clouds).
  std::size_t dropped_nan = 0;
};

/// Validates the header (FIELDS/SIZE/TYPE/COUNT consistent, x y z of TYPE F SIZE 4 or 8, POINTS =
/// WIDTH * HEIGHT > 0, binary data long enough). ASCII bodies are parsed here (PCL accepts short
/// lines and words silently); binary and binary_compressed (LZF) ones are decoded here too,
/// without PCL's io library (PCL's reader is the reference in the tests). x, y, z keep their
/// declared precision. Throws InputError naming the file (and header line) for header errors, a
/// body that does not decode, a coordinate that is +-Inf, or no finite point left.
PcdReadResult ReadPcdPoints(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
PcdReadResult ParsePcdPoints(const std::string& text, const std::string& path);

}  // namespace navspace::internal
