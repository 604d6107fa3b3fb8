#include "navspace/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace navspace {
namespace {
std::string Compose(const std::string& file, long line, const std::string& reason) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!out.empty()) out += ": ";
  return out + reason;
}
}  // namespace

InputError::InputError(const std::string& file, long line, const std::string& reason)
    : std::invalid_argument(Compose(file, line, reason)),
      file_(file),
      line_(line),
      reason_(reason) {}

InputError::InputError(const std::string& reason)
    : std::invalid_argument(reason), reason_(reason) {}

OptionError::OptionError(const std::string& field, const std::string& value,
                         const std::string& rule)
    : std::invalid_argument(field + " = " + value + ". Violated constraint: " + rule),
      field_(field) {}

OutputError::OutputError(const std::string& path, const std::string& reason)
    : std::runtime_error(path.empty() ? reason : path + ": " + reason), path_(path) {}

namespace internal {
void DemandFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "navspace: internal invariant failed at %s:%d: %s (%s)\n", file, line,
               condition, message.c_str());
  std::abort();
}
}  // namespace internal
}  // namespace navspace
