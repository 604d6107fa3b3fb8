#include "navspace/io/map_reader.h"

#include "io/bal_internal.h"
#include "io/colmap_internal.h"
#include "io/pcd_internal.h"
#include "io/ply_internal.h"
#include "io/sniff_internal.h"
#include "io/text_formats_internal.h"
#include "io/text_internal.h"
#include "navspace/core/error.h"

#include <filesystem>

namespace navspace {
namespace {

namespace fs = std::filesystem;

struct PointFormatName {
  PointFormat format;
  const char* name;
};
constexpr PointFormatName kPointFormats[] = {
    {PointFormat::kAuto, "auto"},       {PointFormat::kPly, "ply"},
    {PointFormat::kPcd, "pcd"},         {PointFormat::kXyz, "xyz"},
    {PointFormat::kOrbSlam, "orbslam"}, {PointFormat::kBal, "bal"},
    {PointFormat::kColmap, "colmap"},
};

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

bool LooksLikePcd(std::string_view text) {
  internal::LineReader lines(text);
  std::string_view line;
  while (lines.Next(&line)) {
    const std::string_view t = internal::Trim(line);
    if (t.empty()) continue;
    if (StartsWith(t, "# .PCD")) return true;
    if (t.front() == '#') continue;
    return StartsWith(t, "VERSION");
  }
  return false;
}

}  // namespace

PointFormat ParsePointFormat(const std::string& name) {
  const std::string lower = internal::ToLower(name);
  std::string valid;
  for (const auto& f : kPointFormats) {
    if (lower == f.name) return f.format;
    valid += valid.empty() ? "" : ", ";
    valid += f.name;
  }
  throw OptionError("point_format", "'" + name + "'", "one of " + valid);
}

const char* ToString(PointFormat format) {
  for (const auto& f : kPointFormats) {
    if (f.format == format) return f.name;
  }
  return "unknown";
}

PointFormat DetectPointFormat(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(fs::path(path) / "points3D.txt", ec)) return PointFormat::kColmap;
    throw InputError(path, 0, "is a folder without a COLMAP points3D.txt; expected a map-point file");
  }
  const fs::path p(path);
  const std::string ext = internal::ToLower(p.extension().string());
  const std::string name = internal::ToLower(p.filename().string());
  if (ext == ".ply") return PointFormat::kPly;
  if (ext == ".pcd") return PointFormat::kPcd;
  if (name == "points3d.txt") return PointFormat::kColmap;

  bool truncated = false;
  const std::string text = internal::ReadFilePrefix(path, internal::kSniffBytes, &truncated, "--points-format");
  if (internal::Trim(text).empty()) throw InputError(path, 0, "empty file");
  if (StartsWith(text, "ply\n") || StartsWith(text, "ply\r\n")) return PointFormat::kPly;
  if (LooksLikePcd(text)) return PointFormat::kPcd;
  if (internal::LooksLikeColmapPoints(text)) return PointFormat::kColmap;
  if (name == "images.txt" || internal::LooksLikeColmapImages(text)) {
    throw InputError(path, 0, "is a COLMAP images.txt (poses); the map points are in points3D.txt");
  }
  if (internal::LooksLikeBal(text)) return PointFormat::kBal;

  internal::NumberLines lines;
  if (!internal::SniffNumberLines(text, truncated, internal::kSniffLines, &lines)) {
    throw InputError(path, 0, "cannot tell the map-point format from the content (a line is not "
                              "numeric); pass the format explicitly");
  }
  if (lines.empty()) throw InputError(path, 0, "no points: the file has no data lines");
  long unordered = 0;
  if (internal::LooksLikeOrbSlam(lines, &unordered)) return PointFormat::kOrbSlam;
  if (unordered != 0) {
    throw InputError(path, 0, "looks like an ORB-SLAM MapPointsInKeyFrames dump (a timestamp, then x y z "
                              "triples, different counts per line) but its timestamps decrease at data line " +
                              std::to_string(unordered) + ": sort its lines by time, or pass the format explicitly");
  }
  if (internal::AllTwelve(lines) && internal::LooksLikeKitti(lines)) {
    throw InputError(path, 0, "looks like a KITTI trajectory (12 numbers with a rotation per line), "
                              "not map points; pass the format explicitly if it is xyz");
  }
  if (internal::LooksLikeTum(lines)) {
    throw InputError(path, 0, "looks like a TUM trajectory (timestamp, position, unit quaternion), "
                              "not map points; pass the format explicitly if it is xyz");
  }
  if (internal::AllCountsAtLeast(lines, 3)) return PointFormat::kXyz;
  throw InputError(path, 0, "cannot tell the map-point format from the content (a line has fewer "
                            "than 3 numbers); pass the format explicitly");
}

MapPoints ReadMapPoints(const std::string& path, PointFormat format) {
  if (format == PointFormat::kAuto) format = DetectPointFormat(path);
  MapPoints out;
  switch (format) {
    case PointFormat::kPly:
      out.points = internal::ReadPlyPoints(path);
      break;
    case PointFormat::kPcd:
      out.points = internal::ReadPcdPoints(path).points;
      break;
    case PointFormat::kXyz:
      out.points = internal::ReadXyzPoints(path);
      break;
    case PointFormat::kOrbSlam:
      out = internal::ReadOrbSlamPoints(path);
      break;
    case PointFormat::kBal:
      out = std::move(internal::ReadBal(path).points);
      break;
    case PointFormat::kColmap:
      out = internal::ReadColmapPoints(internal::ColmapFile(path, "points3D.txt"));
      break;
    case PointFormat::kAuto:
      break;
  }
  NAVSPACE_DEMAND(!out.points.empty(), "a reader returned no points without throwing: " + path);
  return out;
}

}  // namespace navspace
