// A downstream user: grows one region in a box of points through the installed package.
#include <navspace/inflation/iris.h>

#include <cstdio>

int main() {
  navspace::Points pts;
  for (double t = -1.0; t <= 1.0; t += 0.1) {
    pts.emplace_back(t, 0.5, 0.0);
    pts.emplace_back(t, -0.5, 0.0);
  }
  const auto box = navspace::Polytope::Box(navspace::Vec3::Constant(-1), navspace::Vec3::Constant(1));
  const auto r = navspace::InflateRegion(navspace::Vec3::Zero(), nullptr, box, pts, pts);
  std::printf("downstream: region with %d faces, certified %d\n", r.polytope.num_faces(),
              r.certificate.certified());
  return r.certificate.certified() && r.polytope.Contains(navspace::Vec3::Zero()) ? 0 : 1;
}
