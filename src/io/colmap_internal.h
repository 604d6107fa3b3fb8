#pragma once
// Private readers of COLMAP's text model (images.txt, points3D.txt).

#include "navspace/core/types.h"

#include <string>
#include <string_view>
#include <vector>

namespace navspace::internal {

struct ColmapImages {
  /// Sorted by IMAGE_ID. position = -R^T t, orientation = R^T for COLMAP's world-to-camera
  /// (q, t); no time stamps.
  Trajectory poses;
  /// image_ids[k] is the IMAGE_ID of poses[k] (ascending).
  std::vector<long long> image_ids;
};

/// `path` itself, or path/name where `path` is a folder.
std::string ColmapFile(const std::string& path, const char* name);

/// Parses images.txt. Throws InputError(file, line, reason).
ColmapImages ReadColmapImages(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
ColmapImages ParseColmapImages(const std::string& text, const std::string& path);

/// Parses points3D.txt; observations refer to ReadColmapImages(images.txt in the same folder),
/// empty if that file does not exist. Throws InputError(file, line, reason), also for a track
/// naming an IMAGE_ID that images.txt lacks.
MapPoints ReadColmapPoints(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
MapPoints ParseColmapPoints(const std::string& text, const std::string& path);

/// COLMAP's own header comments: "# 3D point list" / "# Image list".
bool LooksLikeColmapPoints(std::string_view text);
bool LooksLikeColmapImages(std::string_view text);

}  // namespace navspace::internal
