// regions.json on arbitrary bytes: refused with InputError, or a map whose every region passed
// the load checks, and which writes and reads back to the same regions.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "navspace/core/error.h"
#include "navspace/output/map_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  navspace::FreeSpaceMap map;
  try {
    map = navspace::RegionsFromJson(text, "fuzz.json");
  } catch (const navspace::InputError&) {
    return 0;
  }
  for (const auto& r : map.regions) {
    NAVSPACE_FUZZ_CHECK(
        r.polytope.Contains(r.seed, 1e-3 * (1.0 + r.polytope.b().cwiseAbs().maxCoeff())));
  }
  const navspace::FreeSpaceMap back =
      navspace::RegionsFromJson(navspace::RegionsToJson(map), "again.json");
  NAVSPACE_FUZZ_CHECK(back.regions.size() == map.regions.size());
  NAVSPACE_FUZZ_CHECK(back.adjacency == map.adjacency);
  return 0;
}
