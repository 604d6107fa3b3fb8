#include "navspace/trajectory/bezier.h"

#include <algorithm>

namespace navspace::trajectory {

Vec3 DeCasteljau(Points c, double u) {
  if (c.empty()) return Vec3::Zero();
  for (size_t level = c.size() - 1; level > 0; --level) {
    for (size_t i = 0; i < level; ++i) c[i] = (1.0 - u) * c[i] + u * c[i + 1];
  }
  return c.front();
}

Points BezierPiece::DerivativeControl(int r) const {
  Points c = control;
  for (int k = 0; k < r; ++k) {
    if (c.size() < 2) return {};
    const double scale = static_cast<double>(c.size() - 1) / duration;
    for (size_t i = 0; i + 1 < c.size(); ++i) c[i] = scale * (c[i + 1] - c[i]);
    c.pop_back();
  }
  return c;
}

Vec3 BezierPiece::Evaluate(double t, int r) const {
  const double u = duration > 0.0 ? std::clamp(t / duration, 0.0, 1.0) : 0.0;
  return DeCasteljau(r == 0 ? control : DerivativeControl(r), u);
}

double PiecewiseBezier::Duration() const {
  double total = 0.0;
  for (const BezierPiece& p : pieces) total += p.duration;
  return total;
}

int PiecewiseBezier::PieceAt(double t, double* local) const {
  if (pieces.empty()) return -1;
  double start = 0.0;
  for (size_t k = 0; k < pieces.size(); ++k) {
    if (t < start + pieces[k].duration || k + 1 == pieces.size()) {
      *local = std::clamp(t - start, 0.0, pieces[k].duration);
      return static_cast<int>(k);
    }
    start += pieces[k].duration;
  }
  return -1;
}

Vec3 PiecewiseBezier::Evaluate(double t, int r) const {
  double local = 0.0;
  const int k = PieceAt(t, &local);
  return k < 0 ? Vec3::Zero() : pieces[k].Evaluate(local, r);
}

}  // namespace navspace::trajectory
