#pragma once
// Sizes of the open-addressing tables (linear probing) the carve and the statistical filter's
// grid keep their keys in.

#include <cstddef>

namespace navspace::internal {

/// The slots for `expected` keys: a power of two, at least `minimum` and at least twice as many
/// (a probe then ends within a few slots).
inline size_t OpenTableCapacity(size_t expected, size_t minimum) {
  size_t capacity = minimum;
  while (capacity < 2 * expected) capacity *= 2;
  return capacity;
}

}  // namespace navspace::internal
