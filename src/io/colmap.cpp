#include "io/colmap_internal.h"

#include "io/rotation_internal.h"
#include "io/text_internal.h"
#include "navspace/core/error.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace navspace::internal {
namespace {

namespace fs = std::filesystem;

long long IntField(std::string_view token, const char* field, const std::string& file, long line) {
  long long v = 0;
  if (!ParseIntToken(token, &v)) {
    throw InputError(file, line,
                     std::string(field) + ": expected an integer, found " + Quote(token));
  }
  return v;
}

double RealField(std::string_view token, const char* field, const std::string& file, long line) {
  double v = 0;
  if (!ParseDoubleToken(token, &v)) {
    throw InputError(file, line, std::string(field) + ": non-numeric token " + Quote(token));
  }
  if (!std::isfinite(v)) {
    throw InputError(file, line, std::string(field) + ": non-finite value " + Quote(token));
  }
  return v;
}

bool FirstCommentStartsWith(std::string_view text, std::string_view prefix) {
  LineReader lines(text);
  std::string_view line;
  while (lines.Next(&line)) {
    const std::string_view t = Trim(line);
    if (t.empty()) continue;
    return t.substr(0, prefix.size()) == prefix;
  }
  return false;
}

}  // namespace

std::string ColmapFile(const std::string& path, const char* name) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return (fs::path(path) / name).string();
  return path;
}

ColmapImages ReadColmapImages(const std::string& path) {
  return ParseColmapImages(ReadWholeFile(path), path);
}

ColmapImages ParseColmapImages(const std::string& text, const std::string& path) {
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  struct Entry {
    long long id;
    Pose pose;
  };
  std::vector<Entry> entries;
  std::unordered_map<long long, long> seen;  // id -> line
  while (lines.Next(&line)) {
    if (IsBlankOrComment(line)) continue;
    const long n = lines.line_number();
    SplitWhitespace(line, &tok);
    if (tok.size() < 10) {
      throw InputError(path, n,
                       "image line has " + std::to_string(tok.size()) +
                           " fields, expected 10: IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    }
    const long long id = IntField(tok[0], "IMAGE_ID", path, n);
    static const char* const kNames[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = RealField(tok[1 + i], kNames[i], path, n);
    IntField(tok[8], "CAMERA_ID", path, n);
    const auto [it, inserted] = seen.emplace(id, n);
    if (!inserted) {
      throw InputError(path, n,
                       "IMAGE_ID " + std::to_string(id) + " repeats the image of line " +
                           std::to_string(it->second));
    }
    const Eigen::Quaterniond q_cam_world = CheckedUnitQuaternion(v[0], v[1], v[2], v[3], path, n);
    const Vec3 t(v[4], v[5], v[6]);
    Pose pose;
    pose.orientation = q_cam_world.conjugate();
    pose.position = -(pose.orientation * t);
    pose.has_orientation = true;
    entries.push_back({id, pose});
    // The second line of the pair lists the 2-D points (possibly empty): skip it as COLMAP does.
    lines.Next(&line);
  }
  if (entries.empty()) throw InputError(path, 0, "no poses: the file has no image lines");
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.id < b.id; });
  ColmapImages out;
  out.poses.reserve(entries.size());
  out.image_ids.reserve(entries.size());
  for (const Entry& e : entries) {
    out.poses.push_back(e.pose);
    out.image_ids.push_back(e.id);
  }
  return out;
}

MapPoints ReadColmapPoints(const std::string& path) {
  return ParseColmapPoints(ReadWholeFile(path), path);
}

MapPoints ParseColmapPoints(const std::string& text, const std::string& path) {
  std::unordered_map<long long, std::int32_t> image_index;
  const std::string images = (fs::path(path).parent_path() / "images.txt").string();
  std::error_code ec;
  const bool have_images = fs::exists(images, ec);
  if (have_images) {
    const ColmapImages im = ReadColmapImages(images);
    for (std::size_t k = 0; k < im.image_ids.size(); ++k) {
      image_index.emplace(im.image_ids[k], static_cast<std::int32_t>(k));
    }
  }
  MapPoints out;
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::unordered_map<long long, long> seen;
  while (lines.Next(&line)) {
    if (IsBlankOrComment(line)) continue;
    const long n = lines.line_number();
    SplitWhitespace(line, &tok);
    if (tok.size() < 8 || (tok.size() - 8) % 2 != 0) {
      throw InputError(path, n,
                       "point line has " + std::to_string(tok.size()) +
                           " fields, expected POINT3D_ID X Y Z R G B ERROR followed by "
                           "(IMAGE_ID, POINT2D_IDX) pairs: 8 + 2k fields");
    }
    const long long id = IntField(tok[0], "POINT3D_ID", path, n);
    const double x = RealField(tok[1], "X", path, n);
    const double y = RealField(tok[2], "Y", path, n);
    const double z = RealField(tok[3], "Z", path, n);
    static const char* const kRgb[3] = {"R", "G", "B"};
    for (int i = 0; i < 3; ++i) {
      const long long c = IntField(tok[4 + i], kRgb[i], path, n);
      if (c < 0 || c > 255)
        throw InputError(path, n,
                         std::string(kRgb[i]) + " = " + std::to_string(c) + " is outside [0, 255]");
    }
    RealField(tok[7], "ERROR", path, n);
    const auto [it, inserted] = seen.emplace(id, n);
    if (!inserted) {
      throw InputError(path, n,
                       "POINT3D_ID " + std::to_string(id) + " repeats the point of line " +
                           std::to_string(it->second));
    }
    const auto point = static_cast<std::int32_t>(out.points.size());
    out.points.emplace_back(x, y, z);
    for (std::size_t k = 8; k < tok.size(); k += 2) {
      const long long image_id = IntField(tok[k], "IMAGE_ID", path, n);
      IntField(tok[k + 1], "POINT2D_IDX", path, n);
      if (!have_images) continue;
      const auto found = image_index.find(image_id);
      if (found == image_index.end()) {
        throw InputError(path, n,
                         "track names IMAGE_ID " + std::to_string(image_id) + ", which " + images +
                             " does not list");
      }
      out.observations.push_back({found->second, point});
    }
  }
  if (out.points.empty()) throw InputError(path, 0, "no points: the file has no point lines");
  return out;
}

bool LooksLikeColmapPoints(std::string_view text) {
  return FirstCommentStartsWith(text, "# 3D point list");
}

bool LooksLikeColmapImages(std::string_view text) {
  return FirstCommentStartsWith(text, "# Image list");
}

}  // namespace navspace::internal
