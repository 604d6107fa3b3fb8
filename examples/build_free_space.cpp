// Builds certified free space on the built-in square corridor loop and prints a one-line summary.
#include <navspace/pipeline/build.h>
#include <navspace/world/synthetic_world.h>

#include <cstdio>

int main() {
  const navspace::SyntheticWorld world = navspace::MakeBuiltInWorld("square_loop", 1);
  navspace::BuildReport report;
  const navspace::FreeSpaceMap map =
      navspace::BuildFreeSpace(world.map.points, world.trajectory, {}, &report);
  std::printf("build_free_space: %d regions from %d points, %d certified, %d violations, %.1f ms\n",
              report.regions, report.filters.input_points, report.certified_regions,
              report.certificate_violations, 1e3 * report.total_s);
  return report.regions > 0 && report.certificate_violations == 0 ? 0 : 1;
}
