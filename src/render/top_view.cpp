#include "navspace/render/top_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/format_internal.h"

namespace navspace {
namespace {

using Vec2 = Eigen::Vector2d;

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q / 100.0 * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

TopViewProjection::TopViewProjection(const Vec3& up) : up_(up.normalized()) {
  const std::pair<Vec3, Vec3> axes = AxesAcross(up_);
  e1_ = axes.first;
  e2_ = axes.second;
}

std::vector<Vec2> ConvexHull2d(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  // Andrew's monotone chain.
  std::vector<Vec2> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

std::string RenderTopViewSvg(const FreeSpaceMap& map, const Points& raw_points,
                             const TopViewOptions& options) {
  const TopViewProjection view(map.up);
  auto hull_of = [&](const Points& pts) {
    std::vector<Vec2> q;
    q.reserve(pts.size());
    for (const Vec3& p : pts) q.push_back(view(p));
    return ConvexHull2d(std::move(q));
  };
  // Frame: the trajectory and hull vertices, plus the raw points within the percentile box.
  std::vector<double> xs, ys;
  for (const Vec3& p : raw_points) {
    xs.push_back(view(p).x());
    ys.push_back(view(p).y());
  }
  const double lo = 100.0 - options.frame_percentile, hi = options.frame_percentile;
  Eigen::AlignedBox2d frame;
  if (!xs.empty()) {
    frame.extend(Vec2(Percentile(xs, lo), Percentile(ys, lo)));
    frame.extend(Vec2(Percentile(xs, hi), Percentile(ys, hi)));
  }
  for (const Pose& p : map.trajectory) frame.extend(view(p.position));
  for (const Region& r : map.regions) {
    for (const Vec3& v : r.vertices) frame.extend(view(v));
  }
  if (frame.isEmpty()) frame.extend(Vec2(0, 0));
  const double pad = 0.03 * std::max(frame.sizes().maxCoeff(), 1e-9);
  frame.min() -= Vec2::Constant(pad);
  frame.max() += Vec2::Constant(pad);
  const double w = options.width_px;
  const double s = w / std::max(frame.sizes().x(), 1e-12);
  const double h = std::max(50.0, frame.sizes().y() * s);
  const double title_h = options.title.empty() ? 0.0 : 28.0;
  auto X = [&](double x) { return (x - frame.min().x()) * s; };
  auto Y = [&](double y) { return title_h + (frame.max().y() - y) * s; };
  // The page is appended to one string, every number with two decimals as to_chars writes it
  // (an ostringstream took 10 ms of the ORB-SLAM2 map's view, its 16,000 points' circles and its
  // frontier; the same text).
  std::string out;
  out.reserve(64 * (raw_points.size() + map.obstacles.size() + map.frontier_walls.size()) + 4096);
  auto num = [&out](double v) { internal::AppendFixed2(&out, v); };
  // "x,y" on the page of a map point, and a circle's centre attributes.
  auto at = [&](const Vec3& p) {
    const Vec2 q = view(p);
    num(X(q.x()));
    out += ',';
    num(Y(q.y()));
  };
  auto circle = [&](const Vec3& p, const char* rest) {
    const Vec2 q = view(p);
    out += "<circle cx=\"";
    num(X(q.x()));
    out += "\" cy=\"";
    num(Y(q.y()));
    out += '"';
    out += rest;
  };

  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"";
  num(w);
  out += "\" height=\"";
  num(h + title_h + 40);
  out += "\" viewBox=\"0 0 ";
  num(w);
  out += ' ';
  num(h + title_h + 40);
  out += "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!options.title.empty()) {
    out += "<text x=\"8\" y=\"20\" font-family=\"sans-serif\" font-size=\"16\">";
    out += options.title;
    out += "</text>\n";
  }
  // Hulls: filled, translucent, outlined.
  out += "<g fill=\"#4a90d9\" fill-opacity=\"0.18\" stroke=\"#1f5fa8\" stroke-width=\"1\">\n";
  for (const Region& r : map.regions) {
    const std::vector<Vec2> hull = hull_of(r.vertices);
    if (hull.size() < 3) continue;
    out += "<polygon points=\"";
    for (const Vec2& p : hull) {
      num(X(p.x()));
      out += ',';
      num(Y(p.y()));
      out += ' ';
    }
    out += "\"/>\n";
  }
  out += "</g>\n";
  // Raw points in light grey, kept points darker.
  out += "<g fill=\"#9a9a9a\">\n";
  for (const Vec3& p : raw_points) {
    if (frame.contains(view(p))) circle(p, " r=\"1\"/>\n");
  }
  out += "</g>\n";
  // The frontier of unseen space (occupied policy), one dot per wall.
  if (!map.frontier_walls.empty()) {
    std::vector<std::pair<double, double>> walls;
    for (const Segment& g : map.frontier_walls) {
      walls.emplace_back(X(view(g.a).x()), Y(view(g.a).y()));
    }
    std::sort(walls.begin(), walls.end());
    walls.erase(std::unique(walls.begin(), walls.end(),
                            [](const auto& a, const auto& b) {
                              return std::abs(a.first - b.first) < 0.5 &&
                                     std::abs(a.second - b.second) < 0.5;
                            }),
                walls.end());
    out += "<g fill=\"#e377c2\" fill-opacity=\"0.5\">\n";
    for (const auto& [x, y] : walls) {
      out += "<circle cx=\"";
      num(x);
      out += "\" cy=\"";
      num(y);
      out += "\" r=\"0.8\"/>\n";
    }
    out += "</g>\n";
  }
  out += "<g fill=\"#222222\">\n";
  for (const Vec3& p : map.obstacles) {
    if (frame.contains(view(p))) circle(p, " r=\"1.2\"/>\n");
  }
  out += "</g>\n";
  for (const Segment& seg : options.reference_segments) {
    const Vec2 a = view(seg.a), b = view(seg.b);
    out += "<line x1=\"";
    num(X(a.x()));
    out += "\" y1=\"";
    num(Y(a.y()));
    out += "\" x2=\"";
    num(X(b.x()));
    out += "\" y2=\"";
    num(Y(b.y()));
    out += "\" stroke=\"#d62728\" stroke-width=\"2\"/>\n";
  }
  if (!map.trajectory.empty()) {
    out += "<polyline fill=\"none\" stroke=\"#2ca02c\" stroke-width=\"1.5\" points=\"";
    for (const Pose& p : map.trajectory) {
      at(p.position);
      out += ' ';
    }
    out += "\"/>\n";
  }
  out += "<g fill=\"#ff7f0e\" stroke=\"black\" stroke-width=\"0.5\">\n";
  for (const Region& r : map.regions) circle(r.seed, " r=\"3\"/>\n");
  out += "</g>\n";
  // A round-joined polyline through map points, in `stroke` (its colour and width attributes).
  auto polyline = [&](const Points& points, const char* stroke) {
    out += "<polyline fill=\"none\" ";
    out += stroke;
    out += " stroke-linejoin=\"round\" points=\"";
    for (const Vec3& p : points) {
      at(p);
      out += ' ';
    }
    out += "\"/>\n";
  };
  for (const Points& path : options.paths) {
    if (path.empty()) continue;
    polyline(path, "stroke=\"#7b2cbf\" stroke-width=\"3\"");
    circle(path.front(), " r=\"6\" fill=\"white\" stroke=\"#7b2cbf\" stroke-width=\"3\"/>\n");
    circle(path.back(), " r=\"6\" fill=\"#7b2cbf\"/>\n");
  }
  for (const Points& curve : options.trajectories) {
    if (!curve.empty()) polyline(curve, "stroke=\"#e4572e\" stroke-width=\"2\"");
  }
  // Legend and scale bar.
  const double bar = std::pow(10.0, std::floor(std::log10(frame.sizes().x() / 4.0)));
  const double ly = h + title_h + 16;
  out += "<line x1=\"10\" y1=\"";
  num(ly);
  out += "\" x2=\"";
  num(10 + bar * s);
  out += "\" y2=\"";
  num(ly);
  out += "\" stroke=\"black\" stroke-width=\"2\"/>\n<text x=\"";
  num(16 + bar * s);
  out += "\" y=\"";
  num(ly + 4);
  out += "\" font-family=\"sans-serif\" font-size=\"12\">";
  num(bar);
  out +=
      " map units | blue: regions, black: kept points, grey: raw points, green: trajectory, "
      "orange: seeds";
  if (!map.frontier_walls.empty()) out += ", pink: frontier of unseen space";
  if (!options.paths.empty()) out += ", purple: planned path (ring: start)";
  if (!options.trajectories.empty()) out += ", orange-red: optimized trajectory";
  out += "</text>\n<text x=\"10\" y=\"";
  num(ly + 20);
  out += "\" font-family=\"sans-serif\" font-size=\"12\">seen from above: looking down up = (";
  num(map.up.x());
  out += ", ";
  num(map.up.y());
  out += ", ";
  num(map.up.z());
  out += ") of the map frame</text>\n</svg>\n";
  return out;
}

}  // namespace navspace
