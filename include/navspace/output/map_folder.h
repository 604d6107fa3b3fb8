#pragma once
/// @file
/// A map folder: everything a FreeSpaceMap holds, in files other tools read too, written and read
/// back losslessly (every double bit for bit).
///
///   regions.json   "navspace.regions/1" (map_files.h): the regions, adjacency, margin, the
///                  trajectory with orientations and time stamps, up, the floor and ceiling
///                  (global and per tile), the frontier walls, and the obstacle count
///   obstacles.ply  the kept points, binary little-endian doubles (CloudCompare, MeshLab, PCL)
///   hulls.ply      every region's boundary as one mesh, coloured per region (for viewers;
///                  LoadMap does not read it)
///
/// `navspace build` writes these with its report, pictures and ground truth beside them; `eval`,
/// `plan` and `regulate` read a folder with LoadMap.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "navspace/pipeline/free_space_map.h"

namespace navspace {

/// The files SaveMap writes, in the order it writes them.
const std::vector<std::string>& MapFiles();

/// Writes the map's files into `dir`, created where missing (its parent must exist or be
/// creatable). Each file is replaced atomically (written under a temporary name, then renamed),
/// regions.json last; a LoadMap that comes in between finds the obstacle count disagreeing and
/// refuses the folder. Other files in `dir` are left alone.
/// @returns the names written (MapFiles()).
/// @throws OutputError naming the file or folder that cannot be written; InputError for a map
///         that cannot be saved (a coordinate that is NaN or infinite).
std::vector<std::string> SaveMap(const FreeSpaceMap& map, const std::string& dir);

/// Reads what SaveMap wrote. Every region is checked as RegionsFromJson checks it; obstacles.ply
/// must hold as many points as regions.json counts (a folder whose files come from two builds is
/// refused). A regions.json without an obstacle count (written by hand, or by other tools) is read
/// with no obstacles unless obstacles.ply is beside it.
/// @throws InputError naming the file and the problem: missing, unreadable, malformed, or
///         disagreeing with the other file.
FreeSpaceMap LoadMap(const std::string& dir);

/// A colour per region, cycling through a qualitative palette (hulls.ply, the regulated cloud).
std::array<std::uint8_t, 3> RegionColour(int region);

}  // namespace navspace
