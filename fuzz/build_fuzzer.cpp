// The whole build on a small cloud and trajectory made from the bytes. Either a clear refusal
// (InputError, OptionError) or a map whose every region is certified: no kept point inside any
// region grown by margin - tolerance, checked here again, independently of the builder's own
// certificate, and every seed inside its region.
//
// Layout: byte 0 flags (bit 0: unknown space free, bit 1: no statistical filter, bit 2: no local
// heights), byte 1: poses - 2 (mod 8), then int8 triples / 16 (map units) for the poses, then for
// the points (at most 3000).
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "navspace/pipeline/build.h"
#include "navspace/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::uint8_t flags = data[0];
  const std::size_t poses = 2 + data[1] % 8;
  std::size_t at = 2;
  auto next = [&](navspace::Vec3* v) {
    if (at + 3 > size) return false;
    *v = navspace::Vec3(static_cast<std::int8_t>(data[at]), static_cast<std::int8_t>(data[at + 1]),
                        static_cast<std::int8_t>(data[at + 2])) /
         16.0;
    at += 3;
    return true;
  };
  navspace::Trajectory trajectory;
  navspace::Vec3 v;
  while (trajectory.size() < poses && next(&v)) {
    navspace::Pose p;
    p.position = v;
    p.has_orientation = false;
    trajectory.push_back(p);
  }
  navspace::MapPoints points;
  while (points.points.size() < 3000 && next(&v)) points.points.push_back(v);

  navspace::BuildOptions options;
  options.num_threads = 1;
  options.unknown =
      (flags & 1) ? navspace::UnknownPolicy::kFree : navspace::UnknownPolicy::kOccupied;
  options.filters.statistical_outlier_removal = !(flags & 2);
  options.vertical.local_heights = !(flags & 4);
  navspace::FreeSpaceMap map;
  navspace::BuildReport report;
  try {
    map = navspace::BuildFreeSpace(points, trajectory, options, &report);
  } catch (const navspace::InputError&) {
    return 0;
  } catch (const navspace::OptionError&) {
    return 0;
  }
  NAVSPACE_FUZZ_CHECK(report.certificate_violations == 0);
  const double level = map.margin - options.inflation.certificate_tolerance;
  for (const navspace::Region& r : map.regions) {
    NAVSPACE_FUZZ_CHECK(r.polytope.Contains(r.seed, 1e-9));
    for (const navspace::Vec3& p : map.obstacles)
      NAVSPACE_FUZZ_CHECK(r.polytope.SignedViolation(p) >= level);
  }
  return 0;
}
