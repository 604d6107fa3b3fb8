#pragma once
/// @file
/// Output files that appear complete or not at all: the data goes to a temporary file in the same
/// folder (".NAME.tmp.PID.N", hidden and never mistaken for a result), and Commit() renames it
/// over the final name, which on POSIX replaces an existing file atomically. A run that fails
/// before Commit() leaves the final path as it was (absent or the previous version) and no
/// temporary file. There is no fsync: the guarantee is against failed runs, not power loss.

#include <fstream>
#include <memory>
#include <ostream>
#include <string>

namespace navspace {

/// Writes one file atomically. Not copyable or movable; not thread-safe (one writer per object).
class AtomicFile {
 public:
  /// Creates and opens the temporary file (binary mode). Throws OutputError naming `final_path` if
  /// its folder does not exist or is not writable.
  explicit AtomicFile(std::string final_path);
  /// Removes the temporary file if Commit() was not called (or failed). Never throws.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The stream to write to. Must not be used after Commit() (aborts through NAVSPACE_DEMAND).
  std::ostream& stream();

  /// Flushes, closes and renames the temporary file to the final path. Throws OutputError naming
  /// the final path if any write failed (disk full, ...) or the rename fails; the temporary file
  /// is then removed and the final path left untouched. Call at most once.
  void Commit();

  const std::string& final_path() const { return final_path_; }
  /// The temporary file's path (for tests and messages).
  const std::string& temp_path() const { return temp_path_; }

 private:
  std::string final_path_;
  std::string temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `text` to `path` through AtomicFile. Throws OutputError as AtomicFile does.
void WriteTextFileAtomically(const std::string& path, const std::string& text);

}  // namespace navspace
