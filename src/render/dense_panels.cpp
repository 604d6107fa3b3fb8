#include "navspace/render/dense_panels.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "navspace/render/top_view.h"

namespace navspace {
namespace {

using Vec2 = Eigen::Vector2d;

std::string HeightColour(double f) {
  const std::array<std::uint8_t, 3> c = HeightRgb(f);
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

}  // namespace

std::array<std::uint8_t, 3> HeightRgb(double f) {
  // A viridis-like ramp through five stops.
  static const double stops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  f = std::clamp(f, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(f));
  const double u = f - i;
  std::array<std::uint8_t, 3> c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<std::uint8_t>(stops[i][k] + u * (stops[i + 1][k] - stops[i][k]));
  return c;
}

std::string RenderDensePanelsSvg(const FreeSpaceMap& map, const Points& raw,
                                 const Points& regulated, const Points& refined,
                                 const DensePanelsOptions& options) {
  // One frame for all panels: the kept points, the trajectory and the regulated points.
  const TopViewProjection view(map.up);
  Eigen::AlignedBox2d frame;
  for (const Vec3& p : map.obstacles) frame.extend(view(p));
  for (const Pose& p : map.trajectory) frame.extend(view(p.position));
  for (const Vec3& p : regulated) frame.extend(view(p));
  if (frame.isEmpty()) frame = Eigen::AlignedBox2d(Vec2::Zero(), Vec2::Ones());
  const Vec2 pad = 0.03 * frame.sizes() + Vec2::Constant(1e-9);
  frame.extend(frame.min() - pad);
  frame.extend(frame.max() + pad);
  const double w = options.panel_px;
  const double s = w / frame.sizes().x();
  const double h = frame.sizes().y() * s;
  const double title_h = 28, label_h = 22;
  double zmin = 1e300, zmax = -1e300;
  for (const Points* set : {&regulated, &refined}) {
    for (const Vec3& p : *set) {
      zmin = std::min(zmin, view.Height(p));
      zmax = std::max(zmax, view.Height(p));
    }
  }
  const double zspan = zmax > zmin ? zmax - zmin : 1.0;
  std::ostringstream out;
  out.precision(6);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 2 * w << "\" height=\""
      << title_h + 2 * (h + label_h)
      << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"8\" y=\"20\" font-family=\"sans-serif\" font-size=\"16\">" << options.title
      << "</text>\n";
  auto panel = [&](int k, const std::string& label, auto&& draw) {
    const double ox = (k % 2) * w, oy = title_h + (k / 2) * (h + label_h);
    out << "<g transform=\"translate(" << ox << "," << oy << ")\">\n"
        << "<text x=\"8\" y=\"16\" font-family=\"sans-serif\" font-size=\"14\">" << label
        << "</text>\n"
        << "<g transform=\"translate(0," << label_h << ")\">\n"
        << "<rect width=\"" << w << "\" height=\"" << h
        << "\" fill=\"none\" stroke=\"#cccccc\"/>\n";
    draw([&](double x) { return (x - frame.min().x()) * s; },
         [&](double y) { return h - (y - frame.min().y()) * s; });
    out << "</g></g>\n";
  };
  // Seen from above, floor and ceiling points would hide the walls: those within 4% of the
  // height range of its ends are drawn first, small and pale; the rest by height on top.
  auto near_ends = [&](const Vec3& p) {
    const double z = view.Height(p);
    return z < zmin + 0.04 * zspan || z > zmax - 0.04 * zspan;
  };
  auto dots = [&](const Points& pts, const std::string& fixed, double r) {
    return [&, fixed, r](auto X, auto Y) {
      for (int pass = 0; pass < (fixed.empty() ? 2 : 1); ++pass) {
        for (const Vec3& p : pts) {
          const Vec2 q = view(p);
          if (!frame.contains(q)) continue;
          if (!fixed.empty()) {
            out << "<circle cx=\"" << X(q.x()) << "\" cy=\"" << Y(q.y()) << "\" r=\"" << r
                << "\" fill=\"" << fixed << "\"/>\n";
            continue;
          }
          const bool end = near_ends(p);
          if (end != (pass == 0)) continue;
          out << "<circle cx=\"" << X(q.x()) << "\" cy=\"" << Y(q.y()) << "\" r=\""
              << (end ? 0.5 * r : r) << "\" fill=\""
              << (end ? "#d9d9d9" : HeightColour((view.Height(p) - zmin) / zspan)) << "\"/>\n";
        }
      }
    };
  };
  panel(0, "(a) raw map points (" + std::to_string(raw.size()) + ")", dots(raw, "#444444", 0.9));
  panel(1, "(b) regions over the filtered points", [&](auto X, auto Y) {
    for (const Region& r : map.regions) {
      std::vector<Vec2> corners;
      for (const Vec3& v : r.vertices) corners.push_back(view(v));
      const std::vector<Vec2> hull = ConvexHull2d(std::move(corners));
      if (hull.size() < 3) continue;
      out << "<polygon fill=\"#1f77b4\" fill-opacity=\"0.08\" stroke=\"#1f77b4\" "
             "stroke-width=\"0.6\" points=\"";
      for (const Vec2& p : hull) out << X(p.x()) << "," << Y(p.y()) << " ";
      out << "\"/>\n";
    }
    dots(map.obstacles, "#222222", 0.9)(X, Y);
  });
  panel(2,
        "(c) regulated points (" + std::to_string(regulated.size()) +
            "), colour: height, floor and ceiling pale",
        dots(regulated, "", 0.9));
  panel(3,
        "(d) refined points (" + std::to_string(refined.size()) +
            "), colour: height, floor and ceiling pale",
        dots(refined, "", 0.7));
  out << "</svg>\n";
  return out.str();
}

}  // namespace navspace
