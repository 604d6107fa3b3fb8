#pragma once
// Helpers of the io/ tests: a scratch folder per test, and byte builders for hand-made binary
// files.

#include "navspace/io/map_reader.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

namespace navspace::test {

/// A fresh scratch folder named after the running test.
inline std::string TestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return ScratchDir(std::string(info->test_suite_name()) + "." + info->name());
}

inline std::string Join(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

/// Appends `value` in little-endian (or big-endian) byte order.
template <typename T>
void AppendBytes(std::string* out, T value, bool big_endian = false) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  const bool host_little = first == 1;
  if (host_little == big_endian) std::reverse(b, b + sizeof(T));
  out->append(reinterpret_cast<const char*>(b), sizeof(T));
}

/// Regex-escapes a path so it can be part of a message pattern.
inline std::string Escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::strchr(".^$|()[]{}*+?\\", c) != nullptr) out += '\\';
    out += c;
  }
  return out;
}

/// What one read of points and poses gave is what the two readers gave, bit for bit.
inline void ExpectSameMapWithPoses(const MapWithPoses& both, const MapPoints& points,
                                   const Trajectory& poses) {
  EXPECT_EQ(both.map.points, points.points);
  ASSERT_EQ(both.map.observations.size(), points.observations.size());
  for (std::size_t i = 0; i < points.observations.size(); ++i) {
    ASSERT_EQ(both.map.observations[i].pose, points.observations[i].pose) << i;
    ASSERT_EQ(both.map.observations[i].point, points.observations[i].point) << i;
  }
  ASSERT_EQ(both.trajectory.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(both.trajectory[i].position, poses[i].position) << i;
    EXPECT_EQ(both.trajectory[i].orientation.coeffs(), poses[i].orientation.coeffs()) << i;
  }
}

}  // namespace navspace::test
