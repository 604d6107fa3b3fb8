#pragma once
// Deterministic random numbers: std::mt19937_64 (its output sequence is fixed by the standard)
// with distributions written out here, because std::uniform_real_distribution and
// std::normal_distribution are implementation-defined and would make worlds differ between
// standard libraries.

#include <cmath>
#include <cstdint>
#include <random>

#include "navspace/core/types.h"

namespace navspace::internal {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n), n >= 1.
  std::uint64_t Index(std::uint64_t n) {
    const std::uint64_t i = static_cast<std::uint64_t>(Uniform() * static_cast<double>(n));
    return i < n ? i : n - 1;
  }
  bool Bernoulli(double p) { return Uniform() < p; }

  /// Standard normal by the Box-Muller transform (both values used).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * 3.14159265358979323846 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  /// Standard normal truncated to [-limit, limit] by redrawing.
  double TruncatedNormal(double limit) {
    for (;;) {
      const double x = Normal();
      if (std::abs(x) <= limit) return x;
    }
  }
  /// Uniform direction on the unit sphere.
  Vec3 UnitVector() {
    for (;;) {
      // Drawn in a fixed order (arguments of one call are evaluated in an unspecified order,
      // which made the worlds differ between compilers): z, y, x, as GCC evaluated them.
      const double z = Normal();
      const double y = Normal();
      const double x = Normal();
      const Vec3 v(x, y, z);
      const double n = v.norm();
      if (n > 1e-12) return v / n;
    }
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace navspace::internal
