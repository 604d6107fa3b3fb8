#include "io/text_formats_internal.h"

#include "io/rotation_internal.h"
#include "io/text_internal.h"
#include "navspace/core/error.h"

#include <cstring>
#include <unordered_map>

namespace navspace::internal {
namespace {

// Calls on_line(numbers, line_number) for every data line of the file.
template <typename OnLine>
void ForEachDataLine(const std::string& path, const std::string& text, OnLine on_line) {
  LineReader lines(text);
  std::string_view line;
  std::vector<double> numbers;
  numbers.reserve(64);
  while (lines.Next(&line)) {
    if (IsBlankOrComment(line)) continue;
    ParseNumberLine(line, path, lines.line_number(), &numbers);
    on_line(numbers, lines.line_number());
  }
}

void RequireColumns(const std::vector<double>& numbers, std::size_t min_count, const char* layout,
                    const std::string& path, long line) {
  if (numbers.size() < min_count) {
    throw InputError(path, line,
                     "expected at least " + std::to_string(min_count) + " numbers (" + layout +
                         "), found " + std::to_string(numbers.size()));
  }
}

struct TripleHash {
  std::size_t operator()(const Vec3& p) const {
    std::size_t h = 1469598103934665603ull;
    for (int i = 0; i < 3; ++i) {
      const double v = p[i] + 0.0;  // -0.0 and 0.0 are the same coordinate
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof(bits));
      h ^= bits + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return h;
  }
};
struct TripleEqual {
  bool operator()(const Vec3& a, const Vec3& b) const { return a == b; }
};

}  // namespace

Points ReadXyzPoints(const std::string& path) { return ParseXyzPoints(ReadWholeFile(path), path); }

Points ParseXyzPoints(const std::string& text, const std::string& path) {
  Points points;
  points.reserve(text.size() / 24 + 1);
  ForEachDataLine(path, text, [&](const std::vector<double>& v, long line) {
    RequireColumns(v, 3, "x y z", path, line);
    points.emplace_back(v[0], v[1], v[2]);
  });
  if (points.empty()) throw InputError(path, 0, "no points: the file has no data lines");
  return points;
}

MapPoints ReadOrbSlamPoints(const std::string& path) {
  return ParseOrbSlamPoints(ReadWholeFile(path), path);
}

MapPoints ParseOrbSlamPoints(const std::string& text, const std::string& path) {
  MapPoints out;
  std::unordered_map<Vec3, std::int32_t, TripleHash, TripleEqual> index;
  std::int32_t keyframe = 0;
  ForEachDataLine(path, text, [&](const std::vector<double>& v, long line) {
    if (v.empty() || (v.size() - 1) % 3 != 0) {
      throw InputError(path, line,
                       "expected 1 + 3n numbers (timestamp X1 Y1 Z1 X2 Y2 Z2 ...), found " +
                           std::to_string(v.size()));
    }
    for (std::size_t i = 1; i < v.size(); i += 3) {
      const Vec3 p(v[i], v[i + 1], v[i + 2]);
      // try_emplace makes a node only for a new point (emplace made one for every listing).
      const auto [it, inserted] =
          index.try_emplace(p, static_cast<std::int32_t>(out.points.size()));
      if (inserted) out.points.push_back(p);
      out.observations.push_back({keyframe, it->second});
    }
    ++keyframe;
  });
  if (out.points.empty()) {
    throw InputError(
        path, 0, "no points: " + std::to_string(keyframe) + " keyframe lines list no map points");
  }
  return out;
}

Trajectory ReadTumTrajectory(const std::string& path) {
  return ParseTumTrajectory(ReadWholeFile(path), path);
}

Trajectory ParseTumTrajectory(const std::string& text, const std::string& path) {
  Trajectory poses;
  ForEachDataLine(path, text, [&](const std::vector<double>& v, long line) {
    RequireColumns(v, 8, "timestamp tx ty tz qx qy qz qw", path, line);
    Pose pose;
    pose.timestamp = v[0];
    pose.position = Vec3(v[1], v[2], v[3]);
    pose.orientation = CheckedUnitQuaternion(v[7], v[4], v[5], v[6], path, line);
    pose.has_orientation = true;
    poses.push_back(pose);
  });
  if (poses.empty()) throw InputError(path, 0, "no poses: the file has no data lines");
  return poses;
}

Trajectory ReadKittiTrajectory(const std::string& path) {
  return ParseKittiTrajectory(ReadWholeFile(path), path);
}

Trajectory ParseKittiTrajectory(const std::string& text, const std::string& path) {
  Trajectory poses;
  ForEachDataLine(path, text, [&](const std::vector<double>& v, long line) {
    if (v.size() != 12) {
      throw InputError(
          path, line,
          "expected 12 numbers (row-major 3x4 [R|t]), found " + std::to_string(v.size()));
    }
    Mat3 R;
    R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    Pose pose;
    pose.position = Vec3(v[3], v[7], v[11]);
    pose.orientation = Eigen::Quaterniond(CheckedRotation(R, path, line)).normalized();
    pose.has_orientation = true;
    poses.push_back(pose);
  });
  if (poses.empty()) throw InputError(path, 0, "no poses: the file has no data lines");
  return poses;
}

Trajectory ReadXyzTrajectory(const std::string& path) {
  return ParseXyzTrajectory(ReadWholeFile(path), path);
}

Trajectory ParseXyzTrajectory(const std::string& text, const std::string& path) {
  Trajectory poses;
  ForEachDataLine(path, text, [&](const std::vector<double>& v, long line) {
    RequireColumns(v, 3, "x y z", path, line);
    Pose pose;
    pose.position = Vec3(v[0], v[1], v[2]);
    pose.has_orientation = false;
    poses.push_back(pose);
  });
  if (poses.empty()) throw InputError(path, 0, "no poses: the file has no data lines");
  return poses;
}

}  // namespace navspace::internal
