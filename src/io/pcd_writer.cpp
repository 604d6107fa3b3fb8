#include <cstdio>

#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/pcd.h"

namespace navspace {

void WritePcdPoints(const std::string& path, const Points& pts) {
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) {
      throw InputError(path, 0, "point " + std::to_string(i) + " is not finite");
    }
  }
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "# .PCD v0.7 - written by navspace\n"
      << "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\n"
      << "WIDTH " << pts.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      << "POINTS " << pts.size() << "\nDATA ascii\n";
  char line[96];
  for (const Vec3& p : pts) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out << line;
  }
  file.Commit();
}

}  // namespace navspace
