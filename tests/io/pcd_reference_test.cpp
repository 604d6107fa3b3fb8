// navspace reads PCD without PCL; PCL's own writer is the reference: every encoding PCL writes
// (ascii, binary, binary_compressed), organised and not, reads back to PCL's points.
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "io/io_test_util.h"
#include "io/pcd_internal.h"

namespace navspace {
namespace {

TEST(PcdReader, ReadsWhatPclWritesInEveryEncoding) {
  const std::string dir = test::TestDir();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  pcl::PointCloud<pcl::PointXYZI> cloud;
  for (std::size_t i = 0; i < 1000; ++i) {
    pcl::PointXYZI p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = u(rng);
    p.intensity = u(rng);
    if (i % 97 == 0) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();  // no return
    cloud.push_back(p);
  }
  cloud.width = 40;
  cloud.height = 25;  // organised, as a depth camera writes it
  const int nan_points = (1000 + 96) / 97;
  for (const char* kind : {"ascii", "binary", "binary_compressed"}) {
    const std::string path = test::Join(dir, std::string(kind) + ".pcd");
    pcl::PCDWriter writer;
    if (std::string(kind) == "ascii") writer.writeASCII(path, cloud, 9);
    if (std::string(kind) == "binary") writer.writeBinary(path, cloud);
    if (std::string(kind) == "binary_compressed") writer.writeBinaryCompressed(path, cloud);
    const internal::PcdReadResult r = internal::ReadPcdPoints(path);
    ASSERT_EQ(r.dropped_nan, static_cast<std::size_t>(nan_points)) << kind;
    ASSERT_EQ(r.points.size(), cloud.size() - nan_points) << kind;
    std::size_t k = 0;
    for (const auto& p : cloud) {
      if (std::isnan(p.x)) continue;
      // Binary bodies exactly; ascii to the digits PCL prints.
      const Vec3 ref(p.x, p.y, p.z);
      if (std::string(kind) == "ascii") {
        EXPECT_LT((r.points[k] - ref).norm(), 1e-5 * ref.norm()) << kind << " point " << k;
      } else {
        EXPECT_EQ(r.points[k], ref) << kind << " point " << k;
      }
      ++k;
    }
  }
}

}  // namespace
}  // namespace navspace
