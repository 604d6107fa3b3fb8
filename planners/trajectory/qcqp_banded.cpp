// The convex problem of qcqp_internal.h by a primal-dual interior point method of our own that
// uses its structure: every inequality lies in one piece, every equality in one piece or two
// consecutive ones. Ordered piece, its equality rows, next piece, ..., the KKT matrix is a band
// of about two pieces' width (27 for quintic pieces), factorised as a quasi-definite LDL^T in its
// envelope with no pivoting and no fill outside it: O(pieces) work per iteration instead of a
// general sparse factorisation's set-up.
//
// Method: Mehrotra's predictor-corrector on the slack form g(x) + s = 0, s >= 0, one step length
// for primal and dual, fraction to the boundary 0.995. The limits w |c|^2 <= 1 are written as
// sqrt(w |c|^2 + 1) <= sqrt(2), the same set but linear far outside; their Hessian enters the
// Newton matrix exactly. Each primal diagonal entry is raised by 1e-12 of itself, a pivot of the
// wrong sign is replaced, and the solve is refined against the exact matrix where needed, so the
// steps are those of the exact KKT system.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "qcqp_internal.h"

namespace navspace::trajectory::internal {
namespace {

constexpr double kInfinity = 1e19;  // |bound| at or beyond this: no bound (Ipopt's rule)

// A symmetric matrix in envelope (skyline) storage: row i holds columns first(i)..i.
class Envelope {
  // sum_k a[k] b[k], k < n, vectorised.
  static double Dot(const double* a, const double* b, int n) {
    if (n <= 0) return 0.0;
    return Eigen::Map<const Eigen::VectorXd>(a, n).dot(Eigen::Map<const Eigen::VectorXd>(b, n));
  }

 public:
  void Reset(std::vector<int> first) {
    first_ = std::move(first);
    start_.assign(first_.size() + 1, 0);
    for (size_t i = 0; i < first_.size(); ++i) {
      start_[i + 1] = start_[i] + static_cast<int>(i) - first_[i] + 1;
    }
    values_.assign(start_.back(), 0.0);
    diag_.assign(first_.size(), 0.0);
    inverse_.assign(first_.size(), 0.0);
  }
  int size() const { return static_cast<int>(first_.size()); }
  /// Entry (i, j) of the lower triangle, first(i) <= j <= i.
  double& At(int i, int j) { return values_[start_[i] + j - first_[i]]; }
  /// Index in values() of (i, j) or (j, i), whichever is in the lower triangle.
  int Offset(int i, int j) const {
    if (j > i) std::swap(i, j);
    return start_[i] + j - first_[i];
  }
  std::vector<double>& values() { return values_; }
  const std::vector<double>& values() const { return values_; }
  /// Adds v at (i, j) or (j, i), whichever is in the lower triangle.
  void Add(int i, int j, double v) {
    if (j > i) std::swap(i, j);
    At(i, j) += v;
  }

  /// y = A x.
  void Multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
    y->setZero(size());
    for (int i = 0; i < size(); ++i) {
      const double* row = &values_[start_[i]];
      double yi = 0.0;
      for (int j = first_[i]; j < i; ++j) {
        const double a = row[j - first_[i]];
        yi += a * x(j);
        (*y)(j) += a * x(i);
      }
      (*y)(i) += yi + row[i - first_[i]] * x(i);
    }
  }

  /// In place, A = L D L^T. sign[i] is the sign pivot i must have (+1 primal, -1 dual rows); a
  /// pivot of the wrong sign, or below 1e-16 of the row's diagonal in size, becomes sign[i] times
  /// 1e-8 of that diagonal (`fallback` where the diagonal is zero). Returns how many were
  /// replaced.
  int Factorise(const std::vector<signed char>& sign, double fallback) {
    int replaced = 0;
    std::vector<double> w;  // w[k - first(i)] = L(i, k) d(k) for the row being factorised
    for (int i = 0; i < size(); ++i) {
      const int fi = first_[i];
      double* row = &values_[start_[i]];
      w.resize(i - fi);
      for (int j = fi; j < i; ++j) {
        const int fj = first_[j];
        const double* rj = &values_[start_[j]];
        const int k0 = std::max(fi, fj);
        const double s = row[j - fi] - Dot(&w[k0 - fi], rj + (k0 - fj), j - k0);
        w[j - fi] = s;
        row[j - fi] = s * inverse_[j];
      }
      const double a = std::abs(row[i - fi]);
      double d = row[i - fi] - Dot(w.data(), row, i - fi);
      if (!(sign[i] * d > 1e-16 * a) || !std::isfinite(d)) {
        d = sign[i] * (a > 0.0 ? 1e-8 * a : fallback);
        ++replaced;
      }
      diag_[i] = d;
      inverse_[i] = 1.0 / d;
      row[i - fi] = 1.0;
    }
    return replaced;
  }

  /// x = A^-1 b after Factorise, in place.
  void Solve(Eigen::VectorXd* b) const {
    Eigen::VectorXd& x = *b;
    for (int i = 0; i < size(); ++i) {
      const double* row = &values_[start_[i]];
      x(i) -= Dot(row, x.data() + first_[i], i - first_[i]);
    }
    for (int i = 0; i < size(); ++i) x(i) *= inverse_[i];
    for (int i = size() - 1; i >= 0; --i) {
      const double* row = &values_[start_[i]];
      const double xi = x(i);
      for (int k = first_[i]; k < i; ++k) x(k) -= row[k - first_[i]] * xi;
    }
  }

 private:
  std::vector<int> first_, start_;
  std::vector<double> values_, diag_, inverse_;  // inverse_ = 1 / diag_
};

// An inequality g(x) <= 0: linear, g = c^T x - d; or a norm row, g = sqrt(w |c|^2 + 1) - sqrt(2)
// with c_a = sum_t coef_t x(var_t + a block), the point's coordinate a.
struct Inequality {
  int source = 0;  // index of its row in Qcqp::linear or Qcqp::norms
  bool norm = false;
  bool lower = false;  // a linear row's lower bound (g = lo - a^T x)
  double d = 0.0, weight = 0.0;
  int begin = 0, end = 0;  // its terms in the flat lists: (variable, coefficient)
};

class Solver {
 public:
  explicit Solver(const Qcqp& p) : p_(p) {}

  // "" or why the problem lacks the band structure.
  std::string Analyse() {
    const int B = p_.block;
    if (B <= 0 || p_.hessian.size() % 3 != 0) return "blocks are not three axes per piece";
    pieces_ = static_cast<int>(p_.hessian.size()) / 3;
    per_piece_ = 3 * B;
    n_ = p_.num_vars;
    if (n_ != pieces_ * per_piece_) return "variable count is not pieces x 3 x block";
    // Equality rows by group: group k holds the rows whose first piece is k (they reach piece
    // k + 1 at most).
    std::vector<std::vector<int>> group(pieces_);
    for (int r = 0; r < static_cast<int>(p_.linear.size()); ++r) {
      const Qcqp::LinearRow& row = p_.linear[r];
      if (row.terms.empty()) return "a row without terms";
      int lo = pieces_, hi = -1;
      for (const auto& [j, c] : row.terms) {
        if (j < 0 || j >= n_) return "a row term out of range";
        lo = std::min(lo, j / per_piece_);
        hi = std::max(hi, j / per_piece_);
      }
      if (row.lo == row.hi) {
        if (hi > lo + 1) return "an equality row spans more than two pieces";
        group[lo].push_back(r);
        continue;
      }
      if (hi != lo) return "an inequality row spans two pieces";
      for (const bool lower : {false, true}) {
        const double bound = lower ? row.lo : row.hi;
        if (std::abs(bound) >= kInfinity) continue;
        Inequality q;
        q.source = r;
        q.lower = lower;
        q.d = lower ? -bound : bound;
        q.begin = static_cast<int>(var_.size());
        for (const auto& [j, c] : row.terms) {
          var_.push_back(j);
          coef_.push_back(lower ? -c : c);
        }
        q.end = static_cast<int>(var_.size());
        ineq_.push_back(q);
      }
    }
    linear_rows_ = static_cast<int>(ineq_.size());
    for (int r = 0; r < static_cast<int>(p_.norms.size()); ++r) {
      const Qcqp::NormRow& row = p_.norms[r];
      if (row.piece < 0 || row.piece >= pieces_) return "a norm row's piece out of range";
      Inequality q;
      q.source = r;
      q.norm = true;
      q.weight = row.weight;
      q.begin = static_cast<int>(var_.size());
      for (const auto& [point, c] : row.terms) {
        if (point < 0 || point >= B) return "a norm row's point out of range";
        var_.push_back(3 * row.piece * B + point);  // axis 0; axis a is + a B
        coef_.push_back(c);
      }
      q.end = static_cast<int>(var_.size());
      ineq_.push_back(q);
    }
    // KKT order: piece 0, group 0, piece 1, group 1, ...
    var_pos_.resize(n_);
    int at = 0;
    std::vector<int> first;
    for (int k = 0; k < pieces_; ++k) {
      const int group_before = k == 0 ? 0 : group_start_.back();
      for (int i = 0; i < per_piece_; ++i) {
        var_pos_[k * per_piece_ + i] = at++;
        first.push_back(group_before);  // the previous group's rows reach into this piece
      }
      group_start_.push_back(at);
      for (const int r : group[k]) {
        eq_rows_.push_back(r);
        eq_pos_.push_back(at++);
        first.push_back(var_pos_[k * per_piece_]);
      }
    }
    sign_.assign(at, 1);
    for (const int pos : eq_pos_) sign_[pos] = -1;
    kkt_.Reset(first);
    factor_.Reset(first);
    // What every iteration's matrix starts from: the cost's Hessian and the equality rows.
    for (size_t b = 0; b < p_.hessian.size(); ++b) {
      for (int r = 0; r < B; ++r) {
        for (int c = 0; c <= r; ++c) {
          kkt_.At(var_pos_[b * B + r], var_pos_[b * B + c]) += p_.hessian[b](r, c);
        }
      }
    }
    for (size_t e = 0; e < eq_rows_.size(); ++e) {
      for (const auto& [j, c] : p_.linear[eq_rows_[e]].terms) kkt_.Add(eq_pos_[e], var_pos_[j], c);
    }
    base_ = kkt_.values();
    // A linear row adds lambda / s times a constant outer product: its entries' places and
    // values, once.
    pair_begin_.assign(ineq_.size() + 1, 0);
    for (size_t i = 0; i < ineq_.size(); ++i) {
      const Inequality& q = ineq_[i];
      if (!q.norm) {
        for (int u = q.begin; u < q.end; ++u) {
          for (int v = q.begin; v <= u; ++v) {
            pair_offset_.push_back(kkt_.Offset(var_pos_[var_[u]], var_pos_[var_[v]]));
            // An off-diagonal pair appears once in the lower triangle for both (u, v), (v, u).
            pair_value_.push_back(coef_[u] * coef_[v] * (u != v && var_[u] == var_[v] ? 2.0 : 1.0));
          }
        }
      }
      pair_begin_[i + 1] = static_cast<int>(pair_offset_.size());
    }
    for (int j = 0; j < n_; ++j) diag_offset_.push_back(kkt_.Offset(var_pos_[j], var_pos_[j]));
    if (trace_) {
      std::fprintf(stderr,
                   "kkt: %d variables, %zu equalities, %zu inequalities, %zu in the envelope\n", n_,
                   eq_rows_.size(), ineq_.size(), kkt_.values().size());
    }
    return "";
  }

  QcqpSolution Run(double violation_tolerance, const BandedOptions& options) {
    const double tol = options.optimality_tolerance;
    const int max_iterations = options.max_iterations;
    QcqpSolution out;
    const int m = static_cast<int>(ineq_.size());
    const int me = static_cast<int>(eq_rows_.size());
    Eigen::VectorXd x = p_.start.size() == n_ ? p_.start : Eigen::VectorXd::Zero(n_);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(me);
    Eigen::VectorXd g(m), s(m), lambda(m);
    Values(x, &g);
    const Eigen::VectorXd hx0 = HessianTimes(x);
    const double f0 = 0.5 * x.dot(hx0);
    // Slacks from the start (at least a hundredth of the rows' typical size), multipliers for
    // a complementarity of the cost's gradient times that size.
    double lin_scale = 0.0;
    int lin = 0;
    for (int i = 0; i < m; ++i) {
      if (!ineq_[i].norm) {
        lin_scale += std::abs(g(i));
        ++lin;
      }
    }
    lin_scale = lin > 0 ? std::max(lin_scale / lin, 1e-12) : 1.0;
    const double curvature = QcqpCurvature(p_);
    const double grad_scale = std::max(hx0.cwiseAbs().maxCoeff(), 1e-12);
    const QcqpSolution* warm = options.warm;
    const bool warm_start = warm != nullptr && warm->banded_lambda.size() == m &&
                            warm->banded_y.size() == me && warm->banded_lambda.allFinite() &&
                            warm->banded_y.allFinite();
    if (warm_start) y = warm->banded_y;
    for (int i = 0; i < m; ++i) {
      const double typical = ineq_[i].norm ? 1.0 : lin_scale;
      s(i) = std::max(-g(i), 1e-2 * typical);
      lambda(i) = grad_scale * typical / s(i);
      if (warm_start) lambda(i) = std::max(warm->banded_lambda(i), options.warm_gap * lambda(i));
    }
    const double gap_floor = 1e-14 * std::max(std::abs(f0), 1e-300);
    // The complementarity a well-posed problem has at most, for telling divergence apart.
    const double gap_scale = std::max(std::abs(f0), curvature * lin_scale * lin_scale);

    Eigen::VectorXd rd(n_), re(me), rin(m), hx(n_);
    Eigen::VectorXd dx(n_), dy(me), ds(m), dl(m);
    // Per norm row: w c / root (c = c^T x_a for each axis) and root = sqrt(w |c|^2 + 1).
    std::vector<Eigen::Vector3d> norm_value(m);
    std::vector<double> norm_root(m, 1.0);
    double best_score = std::numeric_limits<double>::infinity();
    double first_violation = 0.0;
    Eigen::VectorXd best_x, best_y, best_lambda;
    for (int it = 0; it <= max_iterations; ++it) {
      // Residuals.
      Values(x, &g, &norm_value, &norm_root);
      hx = HessianTimes(x);
      rd = hx;
      AddEqualityTranspose(y, &rd);
      AddJacobianTranspose(lambda, norm_value, &rd);
      EqualityValues(x, &re);
      rin = g + s;
      const double f = 0.5 * x.dot(hx);
      const double gap = m > 0 ? s.dot(lambda) : 0.0;
      double primal = re.size() > 0 ? re.cwiseAbs().maxCoeff() : 0.0;
      if (linear_rows_ > 0) primal = std::max(primal, rin.head(linear_rows_).cwiseAbs().maxCoeff());
      const double primal_norm =
          m > linear_rows_ ? rin.tail(m - linear_rows_).cwiseAbs().maxCoeff() : 0.0;
      const double dual_scale = std::max(1.0, hx.cwiseAbs().maxCoeff());
      const double dual = rd.cwiseAbs().maxCoeff();
      out.iterations = it;
      if (trace_) {
        std::fprintf(stderr, "it %3d f %.6e primal %.2e norm %.2e dual %.2e gap %.2e rep %d\n", it,
                     f, primal, primal_norm, dual / dual_scale, gap, replaced_);
      }
      const bool feasible = primal <= violation_tolerance && primal_norm <= 1e-9;
      const double gap_tolerance = std::max(tol * std::abs(f), gap_floor);
      if (feasible && dual <= tol * dual_scale && gap <= gap_tolerance) {
        out.converged = true;
        break;
      }
      // The best feasible iterate so far, by how far it is from the tolerances: near the end
      // the barrier's conditioning can spoil a step, and an earlier iterate serves.
      const double score = std::max(dual / (tol * dual_scale), gap / gap_tolerance);
      if (feasible && score < best_score && x.allFinite()) {
        best_score = score;
        best_x = x;
        best_y = y;
        best_lambda = lambda;
      }
      // With no feasible point the multipliers grow without bound while the rows stay violated.
      if (it >= 10 && gap > 1e8 * std::max({gap_scale, std::abs(f)}) &&
          std::max(primal, primal_norm) > violation_tolerance) {
        out.message = "interior point: infeasible (multipliers diverge, rows violated by " +
                      std::to_string(std::max(primal, primal_norm)) + ")";
        break;
      }
      const double violation = std::max(primal, primal_norm);
      if (it == 0) first_violation = violation;
      if (options.give_up_early && violation > violation_tolerance &&
          ((it == 6 && violation > 0.5 * first_violation) ||
           (it == 12 && violation > 1e-2 * first_violation))) {
        out.message = "interior point: rows still violated after " + std::to_string(it) +
                      " iterations (given up early)";
        break;
      }
      const bool exhausted = feasible && gap <= 1e-4 * gap_tolerance;  // nothing left to gain
      if (it == max_iterations || !x.allFinite() || !lambda.allFinite() || exhausted) {
        // Within a thousand times the tolerances (the cost to about 1e-6): accepted.
        if (best_score <= 1e3) {
          x = best_x;
          y = best_y;
          lambda = best_lambda;
          out.converged = true;
        } else {
          out.message = it == max_iterations ? "interior point: iteration limit"
                                             : "interior point: lost accuracy";
        }
        break;
      }
      // The Newton matrix (its primal block depends on lambda / s), factorised once for both
      // the predictor and the corrector.
      Assemble(s, lambda, norm_value, norm_root);
      Factorise();
      const double mu = m > 0 ? gap / m : 0.0;
      // Predictor: rc = -s lambda.
      Eigen::VectorXd rc = -(s.array() * lambda.array()).matrix();
      Step(rd, re, rin, rc, s, lambda, norm_value, &dx, &dy, &ds, &dl);
      double alpha = MaxStep(s, ds, lambda, dl, 1.0);
      if (m > 0) {
        const double mu_aff = (s + alpha * ds).dot(lambda + alpha * dl) / static_cast<double>(m);
        const double sigma = std::pow(std::clamp(mu_aff / std::max(mu, 1e-300), 0.0, 1.0), 3);
        // Corrector.
        rc.array() += sigma * mu - ds.array() * dl.array();
        Step(rd, re, rin, rc, s, lambda, norm_value, &dx, &dy, &ds, &dl);
        alpha = MaxStep(s, ds, lambda, dl, 0.995);
      }
      x += alpha * dx;
      y += alpha * dy;
      s += alpha * ds;
      lambda += alpha * dl;
    }
    Values(x, &g, &norm_value, &norm_root);  // at the returned point
    out.x = x;
    out.lambda_linear = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p_.linear.size()));
    out.lambda_norm = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p_.norms.size()));
    out.banded_y = y;
    out.banded_lambda = lambda;
    for (int e = 0; e < me; ++e) out.lambda_linear(eq_rows_[e]) = y(e);
    for (int i = 0; i < m; ++i) {
      const Inequality& q = ineq_[i];
      if (q.norm) {
        // The multiplier of w |c|^2 <= 1: lambda d(root)/d(w |c|^2).
        out.lambda_norm(q.source) = lambda(i) / (2.0 * norm_root[i]);
      } else {
        out.lambda_linear(q.source) += q.lower ? -lambda(i) : lambda(i);
      }
    }
    return out;
  }

 private:
  // Variable of term t of a norm row on axis a: the point's coordinate a.
  int NormVar(int t, int a) const { return var_[t] + a * p_.block; }

  void Values(const Eigen::VectorXd& x, Eigen::VectorXd* g,
              std::vector<Eigen::Vector3d>* norm_value = nullptr,
              std::vector<double>* roots = nullptr) const {
    for (int i = 0; i < static_cast<int>(ineq_.size()); ++i) {
      const Inequality& q = ineq_[i];
      if (!q.norm) {
        double v = -q.d;
        for (int t = q.begin; t < q.end; ++t) v += coef_[t] * x(var_[t]);
        (*g)(i) = v;
        continue;
      }
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int t = q.begin; t < q.end; ++t) {
        for (int a = 0; a < 3; ++a) c(a) += coef_[t] * x(NormVar(t, a));
      }
      // sqrt(w |c|^2 + 1) - sqrt(2) <= 0, the same set as w |c|^2 <= 1 but growing linearly,
      // so far outside (short durations) a Newton step is not undone by the square.
      const double root = std::sqrt(q.weight * c.squaredNorm() + 1.0);
      (*g)(i) = root - std::sqrt(2.0);
      if (norm_value != nullptr) (*norm_value)[i] = q.weight * c / root;
      if (roots != nullptr) (*roots)[i] = root;
    }
  }

  // out += J^T scale (J: the inequalities' Jacobian), linear rows in one tight loop.
  void AddJacobianTranspose(const Eigen::VectorXd& scale, const std::vector<Eigen::Vector3d>& nv,
                            Eigen::VectorXd* out) const {
    double* o = out->data();
    for (int i = 0; i < linear_rows_; ++i) {
      const double w = scale(i);
      for (int t = ineq_[i].begin; t < ineq_[i].end; ++t) o[var_[t]] += w * coef_[t];
    }
    // A norm row's gradient on term t, axis a: nv[i](a) coef_t.
    for (int i = linear_rows_; i < static_cast<int>(ineq_.size()); ++i) {
      for (int t = ineq_[i].begin; t < ineq_[i].end; ++t) {
        for (int a = 0; a < 3; ++a) o[NormVar(t, a)] += scale(i) * nv[i](a) * coef_[t];
      }
    }
  }
  // out = J v.
  void JacobianTimes(const Eigen::VectorXd& v, const std::vector<Eigen::Vector3d>& nv,
                     Eigen::VectorXd* out) const {
    const double* x = v.data();
    for (int i = 0; i < linear_rows_; ++i) {
      double r = 0.0;
      for (int t = ineq_[i].begin; t < ineq_[i].end; ++t) r += coef_[t] * x[var_[t]];
      (*out)(i) = r;
    }
    for (int i = linear_rows_; i < static_cast<int>(ineq_.size()); ++i) {
      double r = 0.0;
      for (int t = ineq_[i].begin; t < ineq_[i].end; ++t) {
        for (int a = 0; a < 3; ++a) r += nv[i](a) * coef_[t] * x[NormVar(t, a)];
      }
      (*out)(i) = r;
    }
  }

  Eigen::VectorXd HessianTimes(const Eigen::VectorXd& x) const {
    Eigen::VectorXd h(n_);
    const int B = p_.block;
    for (size_t b = 0; b < p_.hessian.size(); ++b) {
      h.segment(b * B, B).noalias() = p_.hessian[b] * x.segment(b * B, B);
    }
    return h;
  }
  void EqualityValues(const Eigen::VectorXd& x, Eigen::VectorXd* re) const {
    for (size_t e = 0; e < eq_rows_.size(); ++e) {
      const Qcqp::LinearRow& row = p_.linear[eq_rows_[e]];
      double v = -row.lo;
      for (const auto& [j, c] : row.terms) v += c * x(j);
      (*re)(e) = v;
    }
  }
  void AddEqualityTranspose(const Eigen::VectorXd& y, Eigen::VectorXd* out) const {
    for (size_t e = 0; e < eq_rows_.size(); ++e) {
      for (const auto& [j, c] : p_.linear[eq_rows_[e]].terms) (*out)(j) += c * y(e);
    }
  }

  void Assemble(const Eigen::VectorXd& s, const Eigen::VectorXd& lambda,
                const std::vector<Eigen::Vector3d>& nv, const std::vector<double>& roots) {
    std::vector<double>& values = kkt_.values();
    std::copy(base_.begin(), base_.end(), values.begin());
    std::vector<int>& terms = terms_;
    std::vector<double>& grad = grad_;
    for (int i = 0; i < static_cast<int>(ineq_.size()); ++i) {
      const Inequality& q = ineq_[i];
      if (!q.norm) {
        const double ratio = lambda(i) / s(i);
        for (int k = pair_begin_[i]; k < pair_begin_[i + 1]; ++k) {
          values[pair_offset_[k]] += ratio * pair_value_[k];
        }
        continue;
      }
      // lambda / s from the barrier; a norm row's Hessian adds -lambda / root along its gradient.
      const double ratio = lambda(i) / s(i) - lambda(i) / roots[i];
      const int need = (q.end - q.begin) * 3;
      if (static_cast<int>(terms.size()) < need) {
        terms.resize(need);
        grad.resize(need);
      }
      int count = 0;
      for (int t = q.begin; t < q.end; ++t) {
        for (int a = 0; a < 3; ++a) {
          terms[count] = var_pos_[NormVar(t, a)];
          grad[count++] = nv[i](a) * coef_[t];
        }
      }
      for (int u = 0; u < count; ++u) {
        for (int v = 0; v <= u; ++v) kkt_.Add(terms[u], terms[v], ratio * grad[u] * grad[v]);
      }
      // and lambda w / root times coef coef^T on each axis.
      const double h = q.weight * lambda(i) / roots[i];
      for (int t = q.begin; t < q.end; ++t) {
        for (int t2 = q.begin; t2 <= t; ++t2) {
          for (int a = 0; a < 3; ++a) {
            kkt_.Add(var_pos_[NormVar(t, a)], var_pos_[NormVar(t2, a)], h * coef_[t] * coef_[t2]);
          }
        }
      }
    }
  }

  void Factorise() {
    std::copy(kkt_.values().begin(), kkt_.values().end(), factor_.values().begin());
    // Each primal diagonal entry raised by 1e-12 of itself: the pieces' blocks alone may be
    // singular (a translation no face near the piece holds); the equality rows are not touched.
    for (const int k : diag_offset_) factor_.values()[k] *= 1.0 + 1e-12;
    replaced_ = factor_.Factorise(sign_, 1e-12);
  }

  // Solves the KKT system for the right-hand side rhs, refining against the exact matrix.
  void SolveKkt(const Eigen::VectorXd& rhs, Eigen::VectorXd* sol) {
    *sol = rhs;
    factor_.Solve(sol);
    // Refined against the exact matrix where a pivot was replaced or the residual says so.
    const double size = std::max(rhs.cwiseAbs().maxCoeff(), 1e-300);
    for (int refine = 0; refine < 2; ++refine) {
      kkt_.Multiply(*sol, &residual_);
      residual_ = rhs - residual_;
      if (replaced_ == 0 && residual_.cwiseAbs().maxCoeff() <= 1e-10 * size) break;
      factor_.Solve(&residual_);
      *sol += residual_;
    }
  }

  void Step(const Eigen::VectorXd& rd, const Eigen::VectorXd& re, const Eigen::VectorXd& rin,
            const Eigen::VectorXd& rc, const Eigen::VectorXd& s, const Eigen::VectorXd& lambda,
            const std::vector<Eigen::Vector3d>& nv, Eigen::VectorXd* dx, Eigen::VectorXd* dy,
            Eigen::VectorXd* ds, Eigen::VectorXd* dl) {
    Eigen::VectorXd bx = -rd;
    scale_ = -(rc.array() + lambda.array() * rin.array()) / s.array();
    AddJacobianTranspose(scale_, nv, &bx);
    Eigen::VectorXd& rhs = rhs_;
    Eigen::VectorXd& sol = sol_;
    rhs.resize(kkt_.size());
    for (int j = 0; j < n_; ++j) rhs(var_pos_[j]) = bx(j);
    for (size_t e = 0; e < eq_pos_.size(); ++e) rhs(eq_pos_[e]) = -re(e);
    SolveKkt(rhs, &sol);
    for (int j = 0; j < n_; ++j) (*dx)(j) = sol(var_pos_[j]);
    for (size_t e = 0; e < eq_pos_.size(); ++e) (*dy)(e) = sol(eq_pos_[e]);
    JacobianTimes(*dx, nv, ds);
    *ds = -rin - *ds;
    *dl = ((rc.array() - lambda.array() * ds->array()) / s.array()).matrix();
  }

  // The largest alpha <= 1 with s + alpha ds >= (1 - tau) s and the same for lambda.
  static double MaxStep(const Eigen::VectorXd& s, const Eigen::VectorXd& ds,
                        const Eigen::VectorXd& l, const Eigen::VectorXd& dl, double tau) {
    double alpha = 1.0;
    for (int i = 0; i < s.size(); ++i) {
      if (ds(i) < 0.0) alpha = std::min(alpha, -tau * s(i) / ds(i));
      if (dl(i) < 0.0) alpha = std::min(alpha, -tau * l(i) / dl(i));
    }
    return alpha;
  }

  const Qcqp& p_;
  bool trace_ = std::getenv("NAVSPACE_IPM_TRACE") != nullptr;
  int pieces_ = 0, per_piece_ = 0, n_ = 0;
  std::vector<Inequality> ineq_;
  std::vector<int> var_;
  std::vector<double> coef_;
  std::vector<int> eq_rows_, eq_pos_, var_pos_, group_start_;
  std::vector<signed char> sign_;
  Envelope kkt_, factor_;
  std::vector<double> base_;                      // the matrix's constant part
  Eigen::VectorXd rhs_, sol_, residual_, scale_;  // Step's and SolveKkt's work space
  int linear_rows_ = 0;  // ineq_[0, linear_rows_) are linear, the rest norm rows
  std::vector<int> pair_begin_, pair_offset_, diag_offset_;
  std::vector<double> pair_value_;
  int replaced_ = 0;        // pivots replaced in the last factorisation
  std::vector<int> terms_;  // one row's gradient entries (KKT positions, values)
  std::vector<double> grad_;
};

}  // namespace

QcqpSolution SolveQcqpBanded(const Qcqp& problem, double violation_tolerance,
                             const BandedOptions& options) {
  Solver solver(problem);
  if (const std::string why = solver.Analyse(); !why.empty()) {
    QcqpSolution out;
    out.message = "interior point: " + why;
    return out;
  }
  return solver.Run(violation_tolerance, options);
}

}  // namespace navspace::trajectory::internal
