#include "navspace/render/profile.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace navspace {

std::string RenderProfileSvg(const std::string& title, const std::vector<double>& times,
                             const std::vector<ProfileCurve>& curves, int width_px) {
  const double w = std::max(200, width_px), panel_h = 180, top = 30, left = 60, right = 45;
  const double h = top + curves.size() * (panel_h + 40) + 10;
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" viewBox=\"0 0 " << w << " " << h << "\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"8\" y=\"20\" font-family=\"sans-serif\" font-size=\"16\">" << title
      << "</text>\n";
  if (times.size() < 2) {
    out << "<text x=\"8\" y=\"50\" font-family=\"sans-serif\" font-size=\"14\">no samples</text>\n"
        << "</svg>\n";
    return out.str();
  }
  const double t0 = times.front(), t1 = std::max(times.back(), t0 + 1e-12);
  const double pw = w - left - right;
  for (size_t c = 0; c < curves.size(); ++c) {
    const ProfileCurve& curve = curves[c];
    const double y0 = top + c * (panel_h + 40) + 20;
    double vmax = curve.limit;
    for (double v : curve.values) vmax = std::max(vmax, std::isfinite(v) ? v : 0.0);
    vmax = vmax > 0.0 ? 1.1 * vmax : 1.0;
    auto X = [&](double t) { return left + (t - t0) / (t1 - t0) * pw; };
    auto Y = [&](double v) { return y0 + panel_h - std::clamp(v / vmax, 0.0, 1.0) * panel_h; };
    out << "<text x=\"" << left << "\" y=\"" << y0 - 6
        << "\" font-family=\"sans-serif\" font-size=\"13\">" << curve.name << " (" << curve.unit
        << ")" << (curve.limit > 0.0 ? ", dashed: the limit" : "") << "</text>\n"
        << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << pw << "\" height=\""
        << panel_h << "\" fill=\"none\" stroke=\"#999999\"/>\n";
    for (int k = 0; k <= 4; ++k) {  // value ticks
      const double v = vmax * k / 4.0;
      out << "<text x=\"" << left - 6 << "\" y=\"" << Y(v) + 4
          << "\" text-anchor=\"end\" font-family=\"sans-serif\" font-size=\"11\">"
          << std::setprecision(3) << v << "</text>\n";
    }
    for (int k = 0; k <= 5; ++k) {  // time ticks
      const double t = t0 + (t1 - t0) * k / 5.0;
      out << "<text x=\"" << X(t) << "\" y=\"" << y0 + panel_h + 14
          << "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"11\">" << t
          << (k == 5 ? " s" : "") << "</text>\n";
    }
    if (curve.limit > 0.0) {
      out << "<line x1=\"" << left << "\" y1=\"" << Y(curve.limit) << "\" x2=\"" << left + pw
          << "\" y2=\"" << Y(curve.limit)
          << "\" stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"6,4\"/>\n";
    }
    out << "<polyline fill=\"none\" stroke=\"#1f5fa8\" stroke-width=\"1.5\" points=\"";
    for (size_t i = 0; i < times.size() && i < curve.values.size(); ++i) {
      out << X(times[i]) << "," << Y(curve.values[i]) << " ";
    }
    out << "\"/>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace navspace
