#include "io/path_order_internal.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>
#include <numeric>

namespace navspace::internal {
namespace {

std::vector<int> PrincipalAxisOrder(const Points& c, Eigen::VectorXd* projection) {
  const int n = static_cast<int>(c.size());
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : c) mean += p;
  mean /= n;
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : c) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Vec3 axis = eig.eigenvectors().col(2);  // largest eigenvalue last
  projection->resize(n);
  for (int i = 0; i < n; ++i) (*projection)(i) = axis.dot(c[i] - mean);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return (*projection)(a) < (*projection)(b); });
  return order;
}

// One end of the longest path in the Euclidean minimum spanning tree (Prim, O(n^2)). For centres
// along a path the tree follows the path, so this is one of its ends even where the path curves
// back on itself (a PCA extreme may then lie mid-path).
int SpanningTreeDiameterEnd(const Points& c) {
  const int n = static_cast<int>(c.size());
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  std::vector<double> best(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> in_tree(n, 0);
  best[0] = 0;
  for (int k = 0; k < n; ++k) {
    int u = -1;
    for (int i = 0; i < n; ++i) {
      if (!in_tree[i] && (u < 0 || best[i] < best[u])) u = i;
    }
    in_tree[u] = 1;
    if (parent[u] >= 0) {
      const double d = (c[u] - c[parent[u]]).norm();
      adj[u].emplace_back(parent[u], d);
      adj[parent[u]].emplace_back(u, d);
    }
    for (int i = 0; i < n; ++i) {
      if (in_tree[i]) continue;
      const double d = (c[i] - c[u]).squaredNorm();
      if (d < best[i]) {
        best[i] = d;
        parent[i] = u;
      }
    }
  }
  // Farthest node (along the tree) from `from`, by an iterative depth-first walk.
  const auto farthest = [&](int from) {
    std::vector<double> dist(n, -1.0);
    std::vector<int> stack = {from};
    dist[from] = 0;
    int far = from;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      if (dist[u] > dist[far] || (dist[u] == dist[far] && u < far)) far = u;
      for (const auto& [v, d] : adj[u]) {
        if (dist[v] < 0) {
          dist[v] = dist[u] + d;
          stack.push_back(v);
        }
      }
    }
    return far;
  };
  return farthest(farthest(0));
}

std::vector<int> NearestNeighbourChain(const Points& c, int start) {
  const int n = static_cast<int>(c.size());
  std::vector<int> order;
  order.reserve(n);
  std::vector<char> used(n, 0);
  int current = start;
  for (int k = 0; k < n; ++k) {
    order.push_back(current);
    used[current] = 1;
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (used[j]) continue;
      const double d = (c[j] - c[current]).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = j;
      }
    }
    if (best < 0) break;
    current = best;
  }
  return order;
}

// 2-opt on an open path: reversing order[i+1..j] replaces edges (i,i+1) and (j,j+1) by (i,j) and
// (i+1,j+1); i = -1 or j = n-1 means there is no edge on that side.
void TwoOpt(const Points& c, std::vector<int>* order) {
  const int n = static_cast<int>(order->size());
  std::vector<int>& o = *order;
  const auto d = [&](int a, int b) { return (c[o[a]] - c[o[b]]).norm(); };
  constexpr double kMinGain = 1e-12;
  constexpr int kMaxPasses = 1000;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    bool improved = false;
    for (int i = -1; i < n - 1; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (i == -1 && j == n - 1) continue;  // reversing everything changes nothing
        double before = 0, after = 0;
        if (i >= 0) {
          before += d(i, i + 1);
          after += d(i, j);
        }
        if (j + 1 < n) {
          before += d(j, j + 1);
          after += d(i + 1, j + 1);
        }
        if (after < before - kMinGain * (1.0 + before)) {
          std::reverse(o.begin() + (i + 1), o.begin() + (j + 1));
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
}

}  // namespace

double PathLength(const Points& centres, const std::vector<int>& order) {
  double length = 0;
  for (std::size_t k = 1; k < order.size(); ++k) {
    length += (centres[order[k]] - centres[order[k - 1]]).norm();
  }
  return length;
}

std::vector<int> OrderAlongPath(const Points& centres) {
  const int n = static_cast<int>(centres.size());
  std::vector<int> best(n);
  std::iota(best.begin(), best.end(), 0);
  if (n <= 2) return best;

  Eigen::VectorXd projection;
  best = PrincipalAxisOrder(centres, &projection);
  if (n <= kMaxTwoOptSize) {
    std::vector<int> chain = NearestNeighbourChain(centres, SpanningTreeDiameterEnd(centres));
    TwoOpt(centres, &chain);
    const double pca_length = PathLength(centres, best);
    const double chain_length = PathLength(centres, chain);
    if (chain_length < pca_length * (1.0 - 1e-9)) best = std::move(chain);
  }
  if (best.front() > best.back()) std::reverse(best.begin(), best.end());
  return best;
}

}  // namespace navspace::internal
