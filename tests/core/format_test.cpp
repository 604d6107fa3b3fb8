// The pictures' two-decimal numbers: AppendFixed2 writes what std::to_chars(v, fixed, 2) does,
// to the byte, on the values where a shortcut could go wrong (halves, values just beside them,
// negative values that round to zero, negative zero, huge and non-finite ones) and on millions
// of ordinary ones.
#include "core/format_internal.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace navspace::internal {
namespace {

// As AppendFixed2's own fallback: a 64-byte buffer, "0" beyond it (past 1e60, off any page).
std::string Reference(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, 2);
  return ec == std::errc() ? std::string(buf, end) : std::string("0");
}

std::string Fast(double v) {
  std::string out = "<";  // appends: what is there stays
  AppendFixed2(&out, v);
  return out.substr(1);
}

TEST(Fixed2, WritesWhatToCharsWrites) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> values = {0.0,          -0.0,
                                0.004,        -0.004,
                                0.005,        -0.005,
                                0.125,        -0.125,
                                0.375,        2.675,
                                1.005,        0.995,
                                99.995,       1e-300,
                                -1e-300,      1e10,
                                -123456.785,  1099511627.76,
                                1.2e10,       1.5e12,
                                -3e15,        1e60,
                                inf,          -inf,
                                std::nan(""), std::numeric_limits<double>::denorm_min()};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> page(-2000.0, 2000.0);
  for (int i = 0; i < 1000000; ++i) values.push_back(page(rng));
  // Exact halves (k + 0.5) / 100 and the doubles next to them, where rounding decides.
  for (int i = 0; i < 200000; ++i) {
    const double half = (static_cast<double>(rng() % 2000000) + 0.5) / 100.0;
    for (const double v : {half, std::nextafter(half, 0.0), std::nextafter(half, inf)}) {
      values.push_back(v);
      values.push_back(-v);
    }
  }
  // About the fast path's end, 2^40 / 100: below it, beside it and above it, with halves.
  for (int i = 0; i < 200000; ++i) {
    const double k =
        std::ldexp(1.0, 39 + static_cast<int>(rng() % 2)) + static_cast<double>(rng() % 1000000);
    for (const double v : {k / 100.0, (k + 0.5) / 100.0, std::nextafter((k + 0.5) / 100.0, inf)}) {
      values.push_back(v);
      values.push_back(-v);
    }
  }
  values.push_back(std::ldexp(1.0, 40) / 100.0);
  values.push_back(std::nextafter(std::ldexp(1.0, 40) / 100.0, 0.0));
  values.push_back(1e100);  // beyond the buffer: "0" by both
  // Dyadic values: their products with 100 are exact, halves among them.
  for (int i = 0; i < 200000; ++i) {
    values.push_back(
        std::ldexp(static_cast<double>(rng() % 100000), -static_cast<int>(rng() % 20)));
  }
  size_t differ = 0;
  for (const double v : values) {
    if (Fast(v) != Reference(v)) {
      if (++differ <= 5) ADD_FAILURE() << v << ": " << Fast(v) << " against " << Reference(v);
    }
  }
  EXPECT_EQ(differ, 0u) << "of " << values.size();
}

}  // namespace
}  // namespace navspace::internal
