// The only translation unit that instantiates PCL's filters.
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "core/pcl_cloud_internal.h"
#include "navspace/filtering/filters.h"

namespace navspace {

std::vector<int> StatisticalOutlierRemoval(const Points& points, int mean_k, double stddev_mul) {
  // Mean neighbour distances need neighbours: with fewer than three points there is no
  // statistic to judge by, and every point is kept.
  if (points.size() < 3) {
    std::vector<int> all(points.size());
    for (size_t i = 0; i < points.size(); ++i) all[i] = static_cast<int>(i);
    return all;
  }
  // PCL works in float: subtract the centroid first so maps far from the origin keep precision.
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  const auto cloud = internal::ToPclCloud(points, centroid);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(std::min<int>(
      mean_k, static_cast<int>(points.size()) - 1 > 0 ? static_cast<int>(points.size()) - 1 : 1));
  sor.setStddevMulThresh(stddev_mul);
  pcl::Indices kept;
  sor.filter(kept);
  return std::vector<int>(kept.begin(), kept.end());
}

}  // namespace navspace
