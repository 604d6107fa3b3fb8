#pragma once
/// @file
/// Error types. Bad user input (files, options) throws one of these, once, at the boundary, with a
/// message naming file, line, field, value and rule. Expected outcomes (a seed that cannot grow, a
/// certificate violation) are results, not exceptions. Broken internal invariants abort through
/// NAVSPACE_DEMAND.

#include <stdexcept>
#include <string>

namespace navspace {

/// Bad input data: unreadable file, wrong columns, NaN, empty cloud, too few poses.
/// what() reads "FILE:LINE: reason" where a file and line are known.
class InputError : public std::invalid_argument {
 public:
  InputError(const std::string& file, long line, const std::string& reason);
  explicit InputError(const std::string& reason);

  const std::string& file() const { return file_; }
  /// 1-based line, or 0 where the error is not tied to a line.
  long line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  long line_ = 0;
  std::string reason_;
};

/// An option out of range. what() reads "FIELD = VALUE. Violated constraint: RULE".
class OptionError : public std::invalid_argument {
 public:
  OptionError(const std::string& field, const std::string& value, const std::string& rule);
};

namespace internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line,
                               const std::string& message);
}  // namespace internal

}  // namespace navspace

/// Aborts with file and line when an internal invariant does not hold. Not for user input.
#define NAVSPACE_DEMAND(condition, message)                                           \
  do {                                                                                \
    if (!(condition)) {                                                               \
      ::navspace::internal::DemandFailed(#condition, __FILE__, __LINE__, (message)); \
    }                                                                                 \
  } while (0)
