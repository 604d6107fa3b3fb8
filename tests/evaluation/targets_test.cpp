// The safety and coverage targets of the occupied policy on both built-in worlds, measured as
// `navspace eval` measures them: a regression here is a regression of the product's main figure.
#include <gtest/gtest.h>

#include "navspace/builder.h"
#include "navspace/evaluation/metrics.h"
#include "navspace/world/synthetic_world.h"

namespace navspace {
namespace {

class BuiltInWorldTargets : public ::testing::TestWithParam<const char*> {};

TEST_P(BuiltInWorldTargets, SafeCoveredCertifiedAndChained) {
  const SyntheticWorld w = MakeBuiltInWorld(GetParam(), 1);
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory, {}, &rep);  // unknown = occupied
  EXPECT_EQ(rep.certificate_violations, 0);
  EXPECT_EQ(rep.certified_regions, rep.regions);
  EXPECT_EQ(rep.blocked_seeds, 0);
  // Consecutive overlap at least 0.98 of the pairs.
  EXPECT_GE(rep.consecutive_overlaps, 0.98 * rep.consecutive_pairs);
  const VolumeMetrics v = ComputeVolumeMetrics(map, w.truth);
  EXPECT_LE(v.unsafe_share, 0.02);
  EXPECT_LE(v.deep_unsafe_share, 0.005);
  EXPECT_GE(v.coverage, 0.80);
  // The paper's behaviour on the same world is far less safe: the comparison the policy exists for.
  BuildOptions paper;
  paper.unknown = UnknownPolicy::kFree;
  const VolumeMetrics f = ComputeVolumeMetrics(BuildFreeSpace(w.map, w.trajectory, paper), w.truth);
  EXPECT_GT(f.unsafe_share, 5.0 * v.unsafe_share);
}

INSTANTIATE_TEST_SUITE_P(Worlds, BuiltInWorldTargets, ::testing::Values("square_loop", "two_loops"));

}  // namespace
}  // namespace navspace
