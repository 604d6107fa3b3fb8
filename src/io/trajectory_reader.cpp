#include "navspace/io/trajectory_reader.h"

#include "io/bal_internal.h"
#include "io/colmap_internal.h"
#include "io/sniff_internal.h"
#include "io/text_formats_internal.h"
#include "io/text_internal.h"
#include "io/bytes_internal.h"
#include "navspace/core/error.h"

#include <filesystem>
#include <optional>

namespace navspace {
namespace {

namespace fs = std::filesystem;

struct TrajectoryFormatName {
  TrajectoryFormat format;
  const char* name;
};
constexpr TrajectoryFormatName kTrajectoryFormats[] = {
    {TrajectoryFormat::kAuto, "auto"},     {TrajectoryFormat::kTum, "tum"},
    {TrajectoryFormat::kKitti, "kitti"},   {TrajectoryFormat::kXyz, "xyz"},
    {TrajectoryFormat::kColmap, "colmap"}, {TrajectoryFormat::kBal, "bal"},
};

}  // namespace

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  const std::string lower = internal::ToLower(name);
  std::string valid;
  for (const auto& f : kTrajectoryFormats) {
    if (lower == f.name) return f.format;
    valid += valid.empty() ? "" : ", ";
    valid += f.name;
  }
  throw OptionError("trajectory_format", "'" + name + "'", "one of " + valid);
}

const char* ToString(TrajectoryFormat format) {
  for (const auto& f : kTrajectoryFormats) {
    if (f.format == format) return f.name;
  }
  return "unknown";
}

namespace {

std::optional<TrajectoryFormat> TrajectoryFormatFromName(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(fs::path(path) / "images.txt", ec)) return TrajectoryFormat::kColmap;
    throw InputError(path, 0,
                     "is a folder without a COLMAP images.txt; expected a trajectory file");
  }
  const fs::path p(path);
  const std::string ext = internal::ToLower(p.extension().string());
  const std::string name = internal::ToLower(p.filename().string());
  if (ext == ".ply" || ext == ".pcd") {
    throw InputError(path, 0, "a " + ext + " file holds points, not a trajectory");
  }
  if (name == "images.txt") return TrajectoryFormat::kColmap;
  if (name == "points3d.txt") {
    throw InputError(path, 0, "is a COLMAP points3D.txt (points); the poses are in images.txt");
  }
  return std::nullopt;
}

TrajectoryFormat TrajectoryFormatFromContent(const std::string& path, std::string_view text,
                                             bool truncated) {
  if (internal::Trim(text).empty()) throw InputError(path, 0, "empty file");
  if (internal::LooksLikeColmapImages(text)) return TrajectoryFormat::kColmap;
  if (internal::LooksLikeBal(text)) return TrajectoryFormat::kBal;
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
                         " (found while telling the trajectory format "
                         "from the content)");
  }
  if (lines.empty()) throw InputError(path, 0, "no poses: the file has no data lines");
  if (internal::LooksLikeKitti(lines)) return TrajectoryFormat::kKitti;
  if (internal::LooksLikeTum(lines)) return TrajectoryFormat::kTum;
  if (internal::AllTwelve(lines)) return TrajectoryFormat::kKitti;  // the reader names the bad line
  if (internal::AllCountsExactly(lines, 3)) return TrajectoryFormat::kXyz;
  std::string counts;
  for (std::size_t i = 0; i < lines.size() && i < 3; ++i)
    counts += (i ? ", " : "") + std::to_string(lines[i].size());
  throw InputError(
      path, 0,
      "cannot tell the trajectory format from the content (the first data lines have " + counts +
          " numbers: not 12 per line (KITTI), not >= 8 with a unit quaternion "
          "(TUM), not 3 (xyz)); pass the format explicitly");
}

}  // namespace

TrajectoryFormat DetectTrajectoryFormat(const std::string& path) {
  if (const auto by_name = TrajectoryFormatFromName(path)) return *by_name;
  bool truncated = false;
  const std::string text =
      internal::ReadFilePrefix(path, internal::kSniffBytes, &truncated, "--trajectory-format");
  return TrajectoryFormatFromContent(path, text, truncated);
}

namespace {

Trajectory ReadTrajectoryAs(TrajectoryFormat format, const std::string& path,
                            const std::string* bytes) {
  Trajectory out;
  switch (format) {
    case TrajectoryFormat::kTum:
      out = bytes ? internal::ParseTumTrajectory(*bytes, path) : internal::ReadTumTrajectory(path);
      break;
    case TrajectoryFormat::kKitti:
      out = bytes ? internal::ParseKittiTrajectory(*bytes, path)
                  : internal::ReadKittiTrajectory(path);
      break;
    case TrajectoryFormat::kXyz:
      out = bytes ? internal::ParseXyzTrajectory(*bytes, path) : internal::ReadXyzTrajectory(path);
      break;
    case TrajectoryFormat::kColmap:
      out = std::move((bytes ? internal::ParseColmapImages(*bytes, path)
                             : internal::ReadColmapImages(internal::ColmapFile(path, "images.txt")))
                          .poses);
      break;
    case TrajectoryFormat::kBal:
      out = std::move((bytes ? internal::ParseBal(*bytes, path) : internal::ReadBal(path)).cameras);
      break;
    case TrajectoryFormat::kAuto:
      break;
  }
  NAVSPACE_DEMAND(!out.empty(), "a reader returned no poses without throwing: " + path);
  return out;
}

}  // namespace

namespace internal {

Trajectory ReadTrajectoryFromBytes(const std::string& bytes, const std::string& name,
                                   TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto) {
    if (const auto by_name = TrajectoryFormatFromName(name)) {
      format = *by_name;
    } else {
      bool truncated = false;
      const std::string_view prefix = SniffPrefix(bytes, kSniffBytes, &truncated);
      format = TrajectoryFormatFromContent(name, prefix, truncated);
    }
  }
  return ReadTrajectoryAs(format, name, &bytes);
}

}  // namespace internal

Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  // Every trajectory format is text: a known one is checked over its first 64 KiB.
  if (const std::optional<std::string> stream =
          internal::ReadIfStream(path, {}, format == TrajectoryFormat::kAuto ? "\n" : "")) {
    return internal::ReadTrajectoryFromBytes(*stream, path, format);
  }
  return ReadTrajectoryAs(format == TrajectoryFormat::kAuto ? DetectTrajectoryFormat(path) : format,
                          path, nullptr);
}

}  // namespace navspace
