#pragma once
/// @file
/// Error types, and the one error policy of navspace's public functions:
/// - a caller's mistake throws, once, at the boundary, with a message naming file, line, field,
///   value and rule: InputError for bad data (files, points, poses, regions, a null or
///   mismatched argument), OptionError for an option out of range, OutputError where a result
///   cannot be written;
/// - expected outcomes (a seed that cannot grow, a certificate violation, a query point outside
///   every region, no path) are results, not exceptions; queries on a non-finite point answer
///   "not free" / "no region" and never throw (their headers say so);
/// - only a broken internal invariant aborts (NAVSPACE_DEMAND): a bug, never the caller's input.
///   Two kinds are kept on purpose, as a container's use after move would be: misuse of an
///   object's protocol by our own code (AtomicFile::stream() after Commit(), a second Commit();
///   the command line tool's OutputFolder likewise), and the built-in worlds' generator checking
///   its own fixed layouts (a drive of fewer than 3 waypoints, outliers that cannot be placed),
///   which no option reaches: their options are validated, with OptionError, before it runs.
/// All three error types derive from std::invalid_argument or std::runtime_error, so a caller
/// may catch them by those too.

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
  /// The option's name, as in report.json ("seed_spacing", "vertical.tile_size").
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A result that cannot be written: folder missing or not writable, disk full. what() reads
/// "PATH: reason".
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& path, const std::string& reason);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

namespace internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line,
                               const std::string& message);
}  // namespace internal

}  // namespace navspace

/// Aborts with file and line when an internal invariant does not hold. Not for user input.
#define NAVSPACE_DEMAND(condition, message)                                          \
  do {                                                                               \
    if (!(condition)) {                                                              \
      ::navspace::internal::DemandFailed(#condition, __FILE__, __LINE__, (message)); \
    }                                                                                \
  } while (0)
