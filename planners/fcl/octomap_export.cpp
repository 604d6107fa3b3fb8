#include "navspace/fcl/octomap_export.h"

#include <octomap/OcTree.h>

#include <cmath>

#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/output/export.h"
#include "navspace/planning/region_index.h"

namespace navspace::fcl {

void FreeSpaceOctoMapOptions::Validate() const {
  if (resolution && !(*resolution > 0.0 && std::isfinite(*resolution))) {
    throw OptionError("resolution", std::to_string(*resolution), "> 0 and finite, or auto");
  }
  if (max_voxels < 1 || max_voxels > 1000000000L) {
    throw OptionError("max_voxels", std::to_string(max_voxels), "in [1, 1e9]");
  }
}

FreeSpaceOctoMapReport WriteFreeSpaceOctoMap(const FreeSpaceMap& map, const std::string& path,
                                             const FreeSpaceOctoMapOptions& options) {
  options.Validate();
  FreeSpaceOctoMapReport report;
  report.resolution = options.resolution ? *options.resolution : AutoExportResolution(map);
  const double res = report.resolution;
  Eigen::AlignedBox3d box;
  for (const Region& r : map.regions) {
    for (const Vec3& v : r.vertices) box.extend(v);
  }
  if (box.isEmpty()) throw InputError("octomap export: the regions have no vertices");
  const Eigen::Array3d voxels = ((box.max() - box.min()).array() / res).ceil() + 1.0;
  if (!(voxels.prod() <= static_cast<double>(options.max_voxels))) {
    throw OptionError("resolution", std::to_string(res),
                      "at most " + std::to_string(options.max_voxels) +
                          " voxels in the regions' box (" +
                          std::to_string(static_cast<long>(voxels.prod())) + " asked)");
  }
  octomap::OcTree tree(res);
  // OctoMap's keys address 2^16 voxels per axis about its origin.
  const double reach = 32767.0 * res;
  if (!(box.min().cwiseAbs().maxCoeff() < reach && box.max().cwiseAbs().maxCoeff() < reach)) {
    throw OptionError(
        "resolution", std::to_string(res),
        "coarse enough for OctoMap's 65536 voxels per axis to reach the map (within " +
            std::to_string(reach) + " of the origin)");
  }
  RegionIndexOptions io;
  io.robot_radius = 0.5 * std::sqrt(3.0) * res;
  const RegionIndex index(map.regions, io);
  const float free_value = tree.getClampingThresMinLog();
  const float occupied_value = tree.getClampingThresMaxLog();
  const octomap::OcTreeKey lo = tree.coordToKey(box.min().x(), box.min().y(), box.min().z());
  const octomap::OcTreeKey hi = tree.coordToKey(box.max().x(), box.max().y(), box.max().z());
  octomap::OcTreeKey k;
  for (k[0] = lo[0]; k[0] <= hi[0]; ++k[0]) {
    for (k[1] = lo[1]; k[1] <= hi[1]; ++k[1]) {
      for (k[2] = lo[2]; k[2] <= hi[2]; ++k[2]) {
        const octomap::point3d c = tree.keyToCoord(k);
        if (index.Contains(Vec3(c.x(), c.y(), c.z()))) {
          tree.setNodeValue(k, free_value, /*lazy_eval=*/true);
        }
      }
    }
  }
  for (const Vec3& p : map.obstacles) {
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) continue;
    tree.setNodeValue(key, occupied_value, /*lazy_eval=*/true);
  }
  tree.updateInnerOccupancy();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    (tree.isNodeOccupied(*it) ? report.occupied_voxels : report.free_voxels) += 1;
  }
  tree.prune();
  report.leaves = tree.getNumLeafNodes();
  AtomicFile file(path);
  if (!tree.writeBinaryConst(file.stream())) throw OutputError(path, "cannot write the OctoMap");
  file.Commit();
  return report;
}

}  // namespace navspace::fcl
