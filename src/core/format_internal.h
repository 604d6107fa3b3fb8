#pragma once
// Numbers in messages: four significant digits ("%.4g"), enough to name a value and a limit;
// numbers in files: 17 ("%.17g"), so that reading them back gives the same double.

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

}  // namespace navspace::internal
