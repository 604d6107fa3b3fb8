#pragma once
/// @file
/// The files `navspace build` writes, and reading regions.json back (for eval and plan).
///
/// regions.json, format "navspace.regions/1", units "map":
///   { "format", "units", "margin",
///     "regions": [ { "id", "seed": [x,y,z], "A": [[a0,a1,a2],...], "b": [...],
///                    "ellipsoid": {"C": [[..],[..],[..]], "d": [x,y,z]},
///                    "vertices": [[x,y,z],...], "triangles": [[i,j,k],...],
///                    "status", "iterations", "certificate": {...} } ],
///     "adjacency": [[i,j], ...],
///     "trajectory": [[x,y,z], ...] }
/// Numbers are written with 17 significant digits, so reading back gives the same doubles.

#include <string>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/pipeline/report.h"

namespace navspace {

std::string RegionsToJson(const FreeSpaceMap& map);

/// Every region is checked (InputError naming the region and the reason): bounded with an
/// interior, finite, its seed and ellipsoid inside, its vertices those of A x <= b (to 1e-6 of
/// its size); adjacency pairs distinct and in range, margin finite and >= 0. "vertices",
/// "triangles" and "ellipsoid" may be left out: they are computed from A and b (the ellipsoid
/// then is the largest inscribed ball).
/// @throws InputError naming `source` and the offending field.
FreeSpaceMap RegionsFromJson(const std::string& text, const std::string& source);

/// Reads a regions.json file. @throws InputError if missing, unreadable or malformed.
FreeSpaceMap ReadRegionsFile(const std::string& path);

/// report.json: counts, resolved options (every default printed), per-stage and per-seed timings,
/// certificate results. `inputs` describes where the data came from (free-form JSON object text,
/// may be "{}").
std::string BuildReportToJson(const BuildReport& report, const BuildOptions& options,
                              const FreeSpaceMap& map, const std::string& inputs_json);

/// A short human-readable summary of a build (what the command line prints).
std::string BuildSummary(const BuildReport& report);

}  // namespace navspace
