#include "navspace/io/map_reader.h"

#include "io/bal_internal.h"
#include "io/colmap_internal.h"
#include "io/pcd_internal.h"
#include "io/ply_internal.h"
#include "io/sniff_internal.h"
#include "io/text_formats_internal.h"
#include "io/text_internal.h"
#include "io/bytes_internal.h"
#include "navspace/core/error.h"

#include <filesystem>
#include <optional>
#include <utility>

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

namespace {

// By what the path says: a folder, an extension, a name. nullopt where the content must decide.
std::optional<PointFormat> PointFormatFromName(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(fs::path(path) / "points3D.txt", ec)) return PointFormat::kColmap;
    throw InputError(path, 0,
                     "is a folder without a COLMAP points3D.txt; expected a map-point file");
  }
  const fs::path p(path);
  const std::string ext = internal::ToLower(p.extension().string());
  const std::string name = internal::ToLower(p.filename().string());
  if (ext == ".ply") return PointFormat::kPly;
  if (ext == ".pcd") return PointFormat::kPcd;
  if (name == "points3d.txt") return PointFormat::kColmap;
  return std::nullopt;
}

PointFormat PointFormatFromContent(const std::string& path, std::string_view text, bool truncated) {
  const std::string name = internal::ToLower(fs::path(path).filename().string());
  if (internal::Trim(text).empty()) throw InputError(path, 0, "empty file");
  if (StartsWith(text, "ply\n") || StartsWith(text, "ply\r\n") || StartsWith(text, "ply\r"))
    return PointFormat::kPly;
  if (LooksLikePcd(text)) return PointFormat::kPcd;
  if (internal::LooksLikeColmapPoints(text)) return PointFormat::kColmap;
  if (name == "images.txt" || internal::LooksLikeColmapImages(text)) {
    throw InputError(path, 0, "is a COLMAP images.txt (poses); the map points are in points3D.txt");
  }
  if (internal::LooksLikeBal(text)) return PointFormat::kBal;
  const long bal_header = internal::LooksLikeBalWithBadHeader(text);
  if (bal_header > 0) {
    throw InputError(path, bal_header,
                     "looks like a BAL problem (lines 'camera point x y') but this line is not "
                     "its header 'cameras points observations' (3 counts); fix it, or pass "
                     "the format explicitly");
  }

  internal::NumberLines lines;
  std::string why;
  long why_line = 0;
  if (!internal::SniffNumberLines(text, truncated, internal::kSniffLines, &lines, &why,
                                  &why_line)) {
    // What every text reader would say of that line, so it is the same error with the format given.
    throw InputError(path, why_line,
                     why +
                         " (found while telling the map-point format "
                         "from the content)");
  }
  if (lines.empty()) throw InputError(path, 0, "no points: the file has no data lines");
  long unordered = 0;
  if (internal::LooksLikeOrbSlam(lines, &unordered)) return PointFormat::kOrbSlam;
  if (unordered != 0) {
    throw InputError(
        path, 0,
        "looks like an ORB-SLAM MapPointsInKeyFrames dump (a timestamp, then x y z "
        "triples, different counts per line) but its timestamps decrease at data line " +
            std::to_string(unordered) + ": sort its lines by time, or pass the format explicitly");
  }
  if (internal::AllTwelve(lines) && internal::LooksLikeKitti(lines)) {
    throw InputError(path, 0,
                     "looks like a KITTI trajectory (12 numbers with a rotation per line), "
                     "not map points; pass the format explicitly if it is xyz");
  }
  if (internal::LooksLikeTum(lines)) {
    throw InputError(path, 0,
                     "looks like a TUM trajectory (timestamp, position, unit quaternion), "
                     "not map points; pass the format explicitly if it is xyz");
  }
  if (internal::AllCountsAtLeast(lines, 3)) return PointFormat::kXyz;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].size() < 3) {
      throw InputError(path, 0,
                       "cannot tell the map-point format from the content (data line " +
                           std::to_string(i + 1) + " has " + std::to_string(lines[i].size()) +
                           " numbers, fewer than x y z); pass the format explicitly");
    }
  }
  throw InputError(path, 0,
                   "cannot tell the map-point format from the content; pass the format explicitly");
}

}  // namespace

PointFormat DetectPointFormat(const std::string& path) {
  if (const auto by_name = PointFormatFromName(path)) return *by_name;
  bool truncated = false;
  const std::string text =
      internal::ReadFilePrefix(path, internal::kSniffBytes, &truncated, "--points-format");
  return PointFormatFromContent(path, text, truncated);
}

namespace {

// The format of a pipe's or device's bytes, as DetectPointFormat tells a file's (`name` names
// the source).
PointFormat PointFormatOfBytes(const std::string& bytes, const std::string& name) {
  if (const auto by_name = PointFormatFromName(name)) return *by_name;
  bool truncated = false;
  const std::string_view prefix = internal::SniffPrefix(bytes, internal::kSniffBytes, &truncated);
  return PointFormatFromContent(name, prefix, truncated);
}

// Reads `path` in `format`, from `bytes` where given (then `path` only names the source).
MapPoints ReadPointsAs(PointFormat format, const std::string& path, const std::string* bytes) {
  MapPoints out;
  switch (format) {
    case PointFormat::kPly:
      out.points = bytes ? internal::ParsePlyPoints(*bytes, path) : internal::ReadPlyPoints(path);
      break;
    case PointFormat::kPcd: {
      internal::PcdReadResult pcd =
          bytes ? internal::ParsePcdPoints(*bytes, path) : internal::ReadPcdPoints(path);
      out.points = std::move(pcd.points);
      out.dropped_nan = pcd.dropped_nan;
      break;
    }
    case PointFormat::kXyz:
      out.points = bytes ? internal::ParseXyzPoints(*bytes, path) : internal::ReadXyzPoints(path);
      break;
    case PointFormat::kOrbSlam:
      out = bytes ? internal::ParseOrbSlamPoints(*bytes, path) : internal::ReadOrbSlamPoints(path);
      break;
    case PointFormat::kBal:
      out = std::move((bytes ? internal::ParseBal(*bytes, path) : internal::ReadBal(path)).points);
      break;
    case PointFormat::kColmap:
      out = bytes ? internal::ParseColmapPoints(*bytes, path)
                  : internal::ReadColmapPoints(internal::ColmapFile(path, "points3D.txt"));
      break;
    case PointFormat::kAuto:
      break;
  }
  NAVSPACE_DEMAND(!out.points.empty(), "a reader returned no points without throwing: " + path);
  return out;
}

}  // namespace

namespace internal {

MapPoints ReadMapPointsFromBytes(const std::string& bytes, const std::string& name,
                                 PointFormat format) {
  if (format == PointFormat::kAuto) format = PointFormatOfBytes(bytes, name);
  return ReadPointsAs(format, name, &bytes);
}

}  // namespace internal

MapPoints ReadMapPoints(const std::string& path, PointFormat format) {
  // A pipe or device is read once: detection and the reader share its bytes.
  // Known formats check their start as their file readers do (ReadWholeFile).
  const std::string_view magic = format == PointFormat::kPly ? internal::kPlyMagic : "";
  const std::string_view text_until = format == PointFormat::kAuto  ? "\n"
                                      : format == PointFormat::kPly ? internal::kPlyHeaderEnd
                                      : format == PointFormat::kPcd ? internal::kPcdHeaderEnd
                                                                    : "";
  if (const std::optional<std::string> stream = internal::ReadIfStream(path, magic, text_until)) {
    return internal::ReadMapPointsFromBytes(*stream, path, format);
  }
  return ReadPointsAs(format == PointFormat::kAuto ? DetectPointFormat(path) : format, path,
                      nullptr);
}

MapWithPoses ReadMapWithPoses(const std::string& path, PointFormat format) {
  auto refuse = [&](PointFormat f) {
    return InputError(path, 0,
                      std::string("the format '") + ToString(f) +
                          "' holds no poses (only a BAL problem holds both): read the "
                          "trajectory from its own file");
  };
  // A format given is refused before anything is read (a pipe would be read to its end).
  if (format != PointFormat::kAuto && format != PointFormat::kBal) throw refuse(format);
  const std::optional<std::string> stream =
      internal::ReadIfStream(path, {}, format == PointFormat::kAuto ? "\n" : "");
  if (format == PointFormat::kAuto) {
    format = stream ? PointFormatOfBytes(*stream, path) : DetectPointFormat(path);
  }
  if (format != PointFormat::kBal) throw refuse(format);
  internal::BalProblem problem =
      stream ? internal::ParseBal(*stream, path) : internal::ReadBal(path);
  return {std::move(problem.points), std::move(problem.cameras)};
}

}  // namespace navspace
