#pragma once
// The folder a command writes: checked before anything is computed, changed only once everything
// is computed. Files are written into a hidden staging folder inside it (".navspace-staging.PID")
// and moved into place by Commit(), the marker file (report.json for build) last, so a folder with
// a marker holds one whole run. Files an earlier run wrote that this run does not replace are
// removed, so no refined cloud or path of an old map lies beside a new one.
#include <string>
#include <vector>

namespace navspace::cli {

class OutputFolder {
 public:
  /// Checks that `dir` can be written by creating it (where missing) and its staging folder:
  /// throws OptionError("out", ...) for an empty name, a file, or a folder that cannot be
  /// created or written. Removes staging folders that killed runs left in `dir` (their process
  /// no longer exists). Writes no file.
  explicit OutputFolder(std::string dir);
  /// Unless Commit() ran, removes the staging folder and the folders the constructor created.
  /// Never throws.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& dir() const { return dir_; }

  /// Where to write the file `name` now (inside the staging folder).
  std::string Stage(const std::string& name);
  /// The staging folder itself, for a writer that names its own files (SaveMap); each file it
  /// wrote must then be passed to Stage().
  const std::string& staging_dir() const { return staging_; }

  /// Moves every staged file into dir(): first removes `marker` (so a half-moved folder is never
  /// taken for a whole one), then moves the others, removes each file of `stale` that was not
  /// staged, and moves `marker` last. Throws OutputError naming the file on failure.
  void Commit(const std::vector<std::string>& stale, const std::string& marker);

 private:
  std::string dir_;
  std::string staging_;
  std::vector<std::string> staged_;
  std::vector<std::string> created_;  // folders the constructor made, innermost first
  void RemoveCreated() noexcept;
  bool committed_ = false;
};

/// Every file `navspace build` (with --dense and --pcd), `regulate`, `plan` and `eval` write in a
/// map folder: what a new build removes where it does not write it again.
const std::vector<std::string>& MapFolderFiles();
/// The files of the dense reconstruction alone (what `regulate` replaces).
const std::vector<std::string>& DenseFiles();

}  // namespace navspace::cli
