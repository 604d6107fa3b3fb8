#pragma once
// Numbers in messages: four significant digits ("%.4g"), enough to name a value and a limit;
// numbers in files: 17 ("%.17g"), so that reading them back gives the same double; on pictures
// (SVG coordinates): two decimals.

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace navspace::internal {

inline std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

inline std::string ExactNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// Appends v with two decimals: the text std::to_chars(v, fixed, 2) gives (the exact value
// rounded, halves to even, "-" on every negative value, -0.00 included), about three times as
// fast (76 against 23 ns here; a page has tens of thousands). |v| 100 rounded decides, except
// within 1/4096 of a half, where the product's rounding (below 2^-13 under 2^40) could decide
// otherwise than the exact value: those, and huge or non-finite values, go to to_chars.
inline void AppendFixed2(std::string* out, double v) {
  const double a = std::abs(v) * 100.0;
  if (a < 1099511627776.0) {  // 2^40
    const double whole = std::floor(a);
    const double rest = a - whole;  // exact
    if (std::abs(rest - 0.5) > 1.0 / 4096) {
      auto r = static_cast<unsigned long long>(whole) + (rest > 0.5 ? 1 : 0);
      char buf[32];
      char* const end = buf + sizeof(buf);
      char* p = end;
      const auto hundredths = static_cast<unsigned>(r % 100);
      r /= 100;
      *--p = static_cast<char>('0' + hundredths % 10);
      *--p = static_cast<char>('0' + hundredths / 10);
      *--p = '.';
      do {
        *--p = static_cast<char>('0' + r % 10);
        r /= 10;
      } while (r != 0);
      if (std::signbit(v)) *--p = '-';
      out->append(p, end);
      return;
    }
  }
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, 2);
  if (ec == std::errc()) {
    out->append(buf, end);
  } else {
    *out += '0';  // beyond 1e60 px: off the page anyway
  }
}

}  // namespace navspace::internal
