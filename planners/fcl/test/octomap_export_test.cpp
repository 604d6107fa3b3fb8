// The map's evidence as an OctoMap: read back by OctoMap itself, free voxels inside the regions,
// every kept point's voxel occupied, everything else unknown.
#include "navspace/fcl/octomap_export.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>

#include "navspace/core/error.h"
#include "navspace/pipeline/build.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace::fcl {
namespace {

bool InSomeRegion(const FreeSpaceMap& map, const Vec3& x) {
  for (const Region& r : map.regions) {
    if (r.polytope.Contains(x, 1e-9)) return true;
  }
  return false;
}

TEST(FreeSpaceOctoMap, ReadBackByOctoMapAgreesWithTheRegions) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory);
  const std::string path = test::ScratchDir("octomap_export") + "/free_space.bt";
  FreeSpaceOctoMapOptions o;
  o.resolution = 0.1;
  const FreeSpaceOctoMapReport report = WriteFreeSpaceOctoMap(map, path, o);
  EXPECT_GT(report.free_voxels, 50000u);
  EXPECT_GT(report.occupied_voxels, 2000u);

  octomap::OcTree tree(path);  // OctoMap's own reader
  ASSERT_EQ(tree.getResolution(), 0.1);
  ASSERT_GT(tree.getNumLeafNodes(), 0u);
  // Every kept point's voxel is occupied.
  for (const Vec3& p : map.obstacles) {
    const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
    ASSERT_NE(node, nullptr);
    ASSERT_TRUE(tree.isNodeOccupied(node));
  }
  // Sampled points: in a free voxel means in a region (the whole voxel is certified); unknown
  // voxels are never in an occupied state.
  Eigen::AlignedBox3d box;
  for (const Region& r : map.regions) {
    for (const Vec3& v : r.vertices) box.extend(v);
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int free = 0, unknown = 0, inside_unknown = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 x = box.min() + (box.max() - box.min()).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    const octomap::OcTreeNode* node = tree.search(x.x(), x.y(), x.z());
    if (node == nullptr) {
      ++unknown;
      inside_unknown += InSomeRegion(map, x);
      continue;
    }
    if (!tree.isNodeOccupied(node)) {
      ++free;
      ASSERT_TRUE(InSomeRegion(map, x)) << x.transpose();
    }
  }
  EXPECT_GT(free, 2000);
  EXPECT_GT(unknown, 5000);
  // The voxels at the regions' edges are left unknown rather than claimed: a small share.
  EXPECT_LT(inside_unknown, free);
}

TEST(FreeSpaceOctoMap, BadOptionsAndFolders) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  BuildOptions bo;
  bo.unknown = UnknownPolicy::kFree;
  const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory, bo);
  FreeSpaceOctoMapOptions o;
  o.resolution = -1.0;
  EXPECT_THROW(WriteFreeSpaceOctoMap(map, test::ScratchDir("octo_bad") + "/a.bt", o), OptionError);
  o.resolution = 1e-4;  // 1e13 voxels
  EXPECT_THROW(WriteFreeSpaceOctoMap(map, test::ScratchDir("octo_bad") + "/a.bt", o), OptionError);
  EXPECT_THROW(WriteFreeSpaceOctoMap(map, "/nonexistent/a.bt", {}), OutputError);
  EXPECT_THROW(WriteFreeSpaceOctoMap(FreeSpaceMap{}, test::ScratchDir("octo_bad") + "/a.bt", {}),
               InputError);
}

}  // namespace
}  // namespace navspace::fcl
