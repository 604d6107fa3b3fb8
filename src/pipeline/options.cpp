// The build options: their rules (Validate) and the unknown-space policy's names.
#include "core/format_internal.h"
#include "navspace/pipeline/build.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/parallel_internal.h"
#include "navspace/core/error.h"

namespace navspace {

void BuildOptions::Validate() const {
  filters.Validate();
  inflation.Validate();
  vertical.Validate();
  observed_free.Validate();
  if (seed_spacing && (!(*seed_spacing > 0.0) || !std::isfinite(*seed_spacing))) {
    throw OptionError("seed_spacing", std::to_string(*seed_spacing),
                      "seed_spacing > 0 and finite, or auto");
  }
  if (box_half_extent && (!(*box_half_extent > 0.0) || !std::isfinite(*box_half_extent))) {
    throw OptionError("box_half_extent", std::to_string(*box_half_extent),
                      "box_half_extent > 0 and finite, or auto");
  }
  if (k_nearest < 1 || k_nearest > 1000000) {
    throw OptionError("k_nearest", std::to_string(k_nearest), "1 <= k_nearest <= 1000000");
  }
  if (num_threads < 0 || num_threads > 1024) {
    throw OptionError("num_threads", std::to_string(num_threads), "0 <= num_threads <= 1024");
  }
  if (max_seeds < 1 || max_seeds > 10000000) {
    throw OptionError("max_seeds", std::to_string(max_seeds), "1 <= max_seeds <= 10000000");
  }
}

namespace {

// Every optional length of the options, by its report.json name.
void ForEachLength(BuildOptions& o,
                   const std::function<void(const char*, std::optional<double>&)>& f) {
  f("seed_spacing", o.seed_spacing);
  f("box_half_extent", o.box_half_extent);
  f("filters.trajectory_distance", o.filters.trajectory_distance);
  f("filters.swept_radius", o.filters.swept_radius);
  f("vertical.floor_height", o.vertical.floor_height);
  f("vertical.ceiling_height", o.vertical.ceiling_height);
  f("vertical.plane_tolerance", o.vertical.plane_tolerance);
  f("vertical.height_cap", o.vertical.height_cap);
  f("vertical.tile_size", o.vertical.tile_size);
  f("observed_free.cell_size", o.observed_free.cell_size);
  f("observed_free.min_ray_stop", o.observed_free.min_ray_stop);
  f("observed_free.viewer_spacing", o.observed_free.viewer_spacing);
  f("observed_free.max_range", o.observed_free.max_range);
}

}  // namespace

namespace {

// The auto lengths as numbers for `scale`, without the checks against it (LengthsFromData
// resolves for made-up scales).
BuildOptions ResolveLengths(const BuildOptions& options, const MapScale& scale) {
  options.Validate();
  BuildOptions o = options;
  const bool occupied = o.unknown == UnknownPolicy::kOccupied;
  o.num_threads = internal::ResolveThreads(o.num_threads);
  // Under the occupied policy the robot radius is also the observed-free sweep's, and larger:
  // regions kept inside seen space are smaller, so seeds come closer and the swept path counts
  // for more.
  if (occupied && !o.filters.swept_radius) o.filters.swept_radius = 0.5 * scale.local;
  o.filters = ResolveFilterOptions(o.filters, scale);
  if (occupied) {
    o.vertical = ResolveVerticalOptions(o.vertical, scale);
    o.observed_free = ResolveObservedFreeOptions(o.observed_free, scale);
    o.observed_free.swept_radius = o.filters.swept_radius.value_or(0.0);
    o.observed_free.num_threads = o.num_threads;
  }
  if (!o.seed_spacing) o.seed_spacing = (occupied ? 0.35 : 1.0) * scale.local;
  // The box holds the next seed and reaches the structure around the path; with floor and
  // ceiling bounding regions, both from any seed between them.
  if (!o.box_half_extent) {
    const double extent = std::max(scale.extent, scale.local);
    o.box_half_extent = std::min(
        extent, std::max({3.0 * scale.local, scale.spread, 1.5 * *o.seed_spacing, scale.height}));
  }
  return o;
}

// Lengths far below the map's detail, or a box beyond its extent: OptionError (see
// ResolveOptions).
void CheckAgainstScale(const BuildOptions& o, const MapScale& scale) {
  const bool occupied = o.unknown == UnknownPolicy::kOccupied;
  // Seeds far closer than the map's detail grow regions that overlap by the thousand: the
  // adjacency grows with their square (minutes and gigabytes), for no region a coarser spacing
  // would not give.
  auto at_least_a_fiftieth = [&](const char* field, double value, const std::string& why) {
    if (!(value >= 0.02 * scale.local)) {
      throw OptionError(field, internal::ShortNumber(value),
                        "at least 1/50 of the map's local scale (" +
                            internal::ShortNumber(0.02 * scale.local) + " map units)" + why);
    }
  };
  at_least_a_fiftieth("seed_spacing", *o.seed_spacing, "");
  if (occupied) {
    at_least_a_fiftieth("observed_free.cell_size", *o.observed_free.cell_size,
                        ": finer cells take minutes and gigabytes");
    if (o.observed_free.viewer_spacing) {
      at_least_a_fiftieth("observed_free.viewer_spacing", *o.observed_free.viewer_spacing,
                          ": closer viewers cast the same rays again");
    }
    // Tiles far below the map's detail hold no points to fit a floor or ceiling to (and their
    // indices overflow).
    const double finest_tile = 1e-3 * scale.local;
    if (o.vertical.tile_size && !(*o.vertical.tile_size >= finest_tile)) {
      throw OptionError("vertical.tile_size", internal::ShortNumber(*o.vertical.tile_size),
                        "at least 1e-3 of the map's local scale (" +
                            internal::ShortNumber(finest_tile) + " map units)");
    }
  }
  const double extent = std::max(scale.extent, scale.local);
  if (*o.box_half_extent > extent * (1.0 + 1e-12)) {
    throw OptionError(
        "box_half_extent", internal::ShortNumber(*o.box_half_extent),
        "at most the extent of the map points (" + internal::ShortNumber(extent) + " map units)");
  }
  // A box far below the map's detail holds no region the geometric tolerances can tell from a
  // point (the regions came out with one vertex and no overlaps).
  const double smallest = std::max(kMinLocalScale, 1e-3 * scale.local);
  if (!(*o.box_half_extent >= smallest)) {
    throw OptionError("box_half_extent", internal::ShortNumber(*o.box_half_extent),
                      "at least 1e-3 of the map's local scale (" + internal::ShortNumber(smallest) +
                          " map units)");
  }
}

}  // namespace

BuildOptions ResolveOptions(const BuildOptions& options, const MapScale& scale) {
  const BuildOptions o = ResolveLengths(options, scale);
  CheckAgainstScale(o, scale);
  return o;
}

std::vector<std::string> LengthsFromData(const BuildOptions& options) {
  // Resolved for two maps of different scales: a length that differs came from the data.
  MapScale a, b;
  a.local = 1.0, a.spread = 1.0, a.extent = 1e12, a.height = 1.0;
  b.local = 2.0, b.spread = 3.0, b.extent = 2e12, b.height = 50.0;
  BuildOptions ra = ResolveLengths(options, a), rb = ResolveLengths(options, b);
  std::vector<std::optional<double>> values;
  ForEachLength(ra, [&](const char*, std::optional<double>& v) { values.push_back(v); });
  std::vector<std::string> out;
  size_t i = 0;
  ForEachLength(rb, [&](const char* name, std::optional<double>& v) {
    if (v != values[i++]) out.push_back(name);
  });
  return out;
}

const char* ToString(UnknownPolicy policy) {
  return policy == UnknownPolicy::kOccupied ? "occupied" : "free";
}

UnknownPolicy ParseUnknownPolicy(const std::string& name) {
  if (name == "free") return UnknownPolicy::kFree;
  if (name == "occupied") return UnknownPolicy::kOccupied;
  throw OptionError("unknown", name, "one of: free, occupied");
}

}  // namespace navspace
