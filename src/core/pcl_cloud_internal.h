#pragma once
// Points into a PCL cloud, for the few translation units that call PCL algorithms.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "navspace/core/types.h"

namespace navspace::internal {

/// `pts - origin` as a float cloud: PCL works in single precision, so subtracting a point near
/// the data keeps maps far from the origin (UTM-like offsets) precise.
inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPclCloud(const Points& pts, const Vec3& origin,
                                                      double scale = 1.0) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(pts.size());
  for (const Vec3& p : pts) {
    const Vec3 q = scale * (p - origin);
    cloud->push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                   static_cast<float>(q.z())));
  }
  return cloud;
}

}  // namespace navspace::internal
