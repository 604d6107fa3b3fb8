// PCL is the reference for navspace's statistical filter: on clouds without gross outliers its
// StatisticalOutlierRemoval keeps the same points, point for point; on any cloud, PCL's kd-tree
// neighbour distances with the documented gross-outlier rule keep the same points.
#include <gtest/gtest.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <random>

#include "core/kdtree_internal.h"
#include "filtering/filters_internal.h"
#include "navspace/filtering/filters.h"
#include "navspace/io/map_reader.h"
#include "navspace/world/synthetic_world.h"
#include "corridor_scene.h"
#include "test_util.h"

namespace navspace {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The float cloud navspace filters: about the coordinate-wise median, rounded (see
// filters_internal.h).
pcl::PointCloud<pcl::PointXYZ>::Ptr Centred(const Points& points) {
  const auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  const Vec3 origin = internal::StatisticalOrigin(points);
  for (const Vec3& p : points) {
    const Eigen::Vector3f f = (p - origin).cast<float>();
    cloud->push_back(pcl::PointXYZ(f.x(), f.y(), f.z()));
  }
  return cloud;
}

std::vector<int> PclKept(const Points& points, int mean_k, double stddev_mul) {
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(Centred(points));
  sor.setMeanK(mean_k);
  sor.setStddevMulThresh(stddev_mul);
  pcl::Indices kept;
  sor.filter(kept);
  return std::vector<int>(kept.begin(), kept.end());
}

// PCL's mean distances (as its StatisticalOutlierRemoval computes them), then the rule of
// navspace/filtering/filters.h: gross outliers beyond the median plus max(20, sqrt(n)) scaled
// median absolute deviations go and stay out of the mean and deviation.
std::vector<int> ReferenceKept(const Points& points, int mean_k, double stddev_mul) {
  const auto cloud = Centred(points);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const int n = static_cast<int>(points.size());
  std::vector<double> distance(n);
  pcl::Indices idx;
  std::vector<float> d2;
  for (int i = 0; i < n; ++i) {
    tree.nearestKSearch(static_cast<pcl::index_t>(i), mean_k + 1, idx, d2);
    double sum = 0.0;
    for (int j = 1; j <= mean_k; ++j) sum += std::sqrt(d2[j]);
    distance[i] = static_cast<float>(sum / mean_k);
  }
  const double median = Median(distance);
  std::vector<double> deviation(n);
  for (int i = 0; i < n; ++i) deviation[i] = std::abs(distance[i] - median);
  const double mad = 1.4826 * Median(deviation);
  const double gross = median + std::max(20.0, std::sqrt(static_cast<double>(n))) * mad;
  double sum = 0.0, squares = 0.0;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (mad > 0.0 && distance[i] > gross) continue;
    sum += distance[i];
    squares += distance[i] * distance[i];
    ++count;
  }
  const double threshold =
      sum / count + stddev_mul * std::sqrt((squares - sum * sum / count) / (count - 1));
  std::vector<int> kept;
  for (int i = 0; i < n; ++i) {
    if (!(mad > 0.0 && distance[i] > gross) && distance[i] <= threshold) kept.push_back(i);
  }
  return kept;
}

void ExpectSameAsReference(const Points& points, int mean_k, double stddev_mul) {
  const std::vector<int> ours = StatisticalOutlierRemoval(points, mean_k, stddev_mul, 2);
  EXPECT_LT(ours.size(), points.size()) << "the case removes nothing, so tests nothing";
  EXPECT_EQ(ours, ReferenceKept(points, mean_k, stddev_mul))
      << points.size() << " points, k = " << mean_k;
  EXPECT_EQ(ours, StatisticalOutlierRemoval(points, mean_k, stddev_mul, 1)) << "1 thread";
}

void ExpectSameAsPcl(const Points& points, int mean_k, double stddev_mul) {
  const std::vector<int> ours = StatisticalOutlierRemoval(points, mean_k, stddev_mul, 2);
  const std::vector<int> pcl_kept = PclKept(points, mean_k, stddev_mul);
  EXPECT_LT(ours.size(), points.size()) << "the case removes nothing, so tests nothing";
  EXPECT_EQ(ours, pcl_kept) << points.size() << " points, k = " << mean_k;
}

// A Gaussian sheet with 300 duplicates (ties at distance 0) and a lattice at `lattice_x` of the
// given spacing (many equal distances).
Points SheetWithTies(double lattice_x, double spacing) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  Points pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(g(rng), g(rng), 0.1 * g(rng));
  for (int i = 0; i < 300; ++i) pts.push_back(pts[i]);
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y)
      for (int z = 0; z < 6; ++z)
        pts.emplace_back(lattice_x + spacing * x, spacing * y, spacing * z);
  return pts;
}

TEST(StatisticalFilterReference, SameAsPclWithoutGrossOutliers) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  for (const int k : {1, 5, 20, 50}) ExpectSameAsPcl(w.map.points, k, 1.0);
  ExpectSameAsPcl(w.map.points, 20, 2.0);
  const Points pts = SheetWithTies(1.0, 0.05);
  ExpectSameAsPcl(pts, 20, 1.0);
  ExpectSameAsPcl(pts, 10, 0.5);
}

TEST(StatisticalFilterReference, OrbSlam2MapAsPclsDistancesWithTheGrossRule) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const MapPoints map =
      ReadMapPoints(data + "/orbslam2_mono_keyframes_mappoints/MapPointsInKeyFrames.txt");
  for (const int k : {8, 20}) ExpectSameAsReference(map.points, k, 1.0);
  ExpectSameAsReference(map.points, 20, 3.0);
}

// Duplicates, a lattice, clusters of different density and a sparse halo, near the origin and
// far from it.
TEST(StatisticalFilterReference, TiesClustersAndFarMapsAsPclsDistancesWithTheGrossRule) {
  Points pts = SheetWithTies(5.0, 0.1);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 200; ++i) pts.emplace_back(-8 + 4 * g(rng), 4 * g(rng), 4 * g(rng));
  pts.emplace_back(1e4, 0, 0);
  for (const int k : {1, 3, 20, 100}) ExpectSameAsReference(pts, k, 1.0);
  Points far = pts;
  for (Vec3& p : far) p += Vec3(4.2e5, -1.3e6, 250.0);
  ExpectSameAsReference(far, 20, 1.0);
}

// Each point's k + 1 smallest squared distances (itself first) by brute force, in the float
// cloud the filter searches and with the tree's arithmetic: the reference a search must equal.
std::vector<float> BruteForceNearest(const Points& points, int k) {
  const Vec3 origin = internal::StatisticalOrigin(points);
  std::vector<Eigen::Vector3f> cloud;
  for (const Vec3& p : points) cloud.push_back((p - origin).cast<float>());
  const size_t n = cloud.size(), width = static_cast<size_t>(k) + 1;
  std::vector<float> nearest(n * width), all(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) all[j] = internal::TreeSquaredDistance(cloud[i], cloud[j]);
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(width), all.end());
    std::copy(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(width), &nearest[i * width]);
  }
  return nearest;
}

// With two threads or more the cloud is cut into parts (one per thread, a power of two, at least
// 1,024 points each), each with its own kd-tree, and a point near a cut finds some of its
// neighbours across it. Every point's k + 1 nearest must be the brute force's to the bit, for
// every thread count, and the points kept PCL's distances' with the gross rule: a corridor cut
// into up to 8 parts (with duplicates); parts smaller than k + 1 (k = 1,500 on 2,100 points:
// the own part's list never fills); a cloud half of it one point repeated (a part all on one
// value cannot be cut further).
TEST(StatisticalFilterReference, EveryThreadCountGivesTheBruteForceNearest) {
  Points corridor = test::MakeCorridor(7, 9000, 10.0).points;
  for (int i = 0; i < 300; ++i) corridor.push_back(corridor[static_cast<size_t>(29 * i)]);
  Points small = test::MakeCorridor(8, 2100, 3.0).points;
  Points repeated = test::MakeCorridor(9, 4200, 4.0).points;
  for (int i = 0; i < 4200; ++i) repeated.emplace_back(1.0, 0.25, 0.5);
  struct Case {
    const Points* points;
    int k;
  };
  for (const Case& c : {Case{&corridor, 20}, Case{&small, 1500}, Case{&repeated, 20}}) {
    const Points& pts = *c.points;
    const std::vector<float> reference = BruteForceNearest(pts, c.k);
    const std::vector<int> kept = ReferenceKept(pts, c.k, 1.0);
    for (const int threads : {1, 2, 3, 4, 8}) {
      internal::StatisticalState state;
      EXPECT_EQ(internal::StatisticalOutlierRemoval(pts, c.k, 1.0, threads, &state), kept)
          << pts.size() << " points, k = " << c.k << ", " << threads << " threads";
      ASSERT_EQ(state.nearest.size(), reference.size());
      size_t differ = 0;
      for (size_t i = 0; i < reference.size(); ++i) differ += state.nearest[i] != reference[i];
      EXPECT_EQ(differ, 0u) << pts.size() << " points, k = " << c.k << ", " << threads
                            << " threads: nearest distances that differ from the brute force's";
    }
  }
}

}  // namespace
}  // namespace navspace
