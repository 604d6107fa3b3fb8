#include "cli/output_folder.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <system_error>

#include "navspace/core/error.h"

namespace navspace::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char kStagingPrefix[] = ".navspace-staging.";

// Removes staging folders of runs that were killed before Commit (their PID is gone).
void RemoveAbandonedStaging(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(kStagingPrefix, 0) != 0) continue;
    const std::string pid_text = name.substr(sizeof(kStagingPrefix) - 1);
    if (pid_text.empty() || !std::all_of(pid_text.begin(), pid_text.end(), ::isdigit)) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid <= 0 || (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

}  // namespace

OutputFolder::OutputFolder(std::string dir) : dir_(std::move(dir)) {
  if (dir_.empty()) throw OptionError("out", "''", "an output folder");
  std::error_code ec;
  const fs::path p(dir_);
  // The folders that do not exist yet are created now (and removed again if the run fails), and
  // the staging folder too: a real write, so a folder that cannot be written fails here, before
  // anything is computed.
  for (fs::path q = fs::absolute(p, ec); !q.empty() && !fs::exists(q, ec); q = q.parent_path()) {
    created_.push_back(q.string());
    if (q == q.parent_path()) break;
  }
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
    const fs::path parent = fs::path(*it).parent_path();
    if (fs::exists(parent, ec) && !fs::is_directory(parent, ec)) {
      RemoveCreated();
      throw OptionError("out", dir_, "a folder path (" + parent.string() + " is a file)");
    }
    if (!fs::create_directory(*it, ec) && ec) {
      // RemoveCreated clears created_, which *it points into: the message is made first.
      const std::string why = "a folder this user can create (" + *it + ": " + ec.message() + ")";
      RemoveCreated();
      throw OptionError("out", dir_, why);
    }
  }
  if (!fs::is_directory(p, ec)) throw OptionError("out", dir_, "a folder (this is a file)");
  RemoveAbandonedStaging(p);
  staging_ = (p / (kStagingPrefix + std::to_string(getpid()))).string();
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec)) {
    staging_.clear();
    RemoveCreated();
    throw OptionError("out", dir_, "a folder this user can write (" + ec.message() + ")");
  }
}

void OutputFolder::RemoveCreated() noexcept {
  std::error_code ignored;
  for (const std::string& d : created_) fs::remove(d, ignored);  // only removes empty folders
  created_.clear();
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ignored;
  if (!staging_.empty()) fs::remove_all(staging_, ignored);
  RemoveCreated();
}

std::string OutputFolder::Stage(const std::string& name) {
  NAVSPACE_DEMAND(!committed_, "OutputFolder::Stage after Commit");
  if (std::find(staged_.begin(), staged_.end(), name) == staged_.end()) staged_.push_back(name);
  return (fs::path(staging_) / name).string();
}

void OutputFolder::Commit(const std::vector<std::string>& stale, const std::string& marker) {
  NAVSPACE_DEMAND(!committed_, "OutputFolder::Commit called twice");
  const fs::path dir(dir_);
  std::error_code ec;
  fs::remove(dir / marker, ec);
  if (ec) throw OutputError((dir / marker).string(), "cannot remove the old file: " + ec.message());
  auto move = [&](const std::string& name) {
    fs::rename(fs::path(staging_) / name, dir / name, ec);
    if (ec)
      throw OutputError((dir / name).string(),
                        "cannot move the new file into place: " + ec.message());
  };
  for (const std::string& name : staged_) {
    if (name != marker) move(name);
  }
  for (const std::string& name : stale) {
    if (name == marker || std::find(staged_.begin(), staged_.end(), name) != staged_.end())
      continue;
    fs::remove(dir / name, ec);
    if (ec)
      throw OutputError((dir / name).string(),
                        "cannot remove a file of the earlier run: " + ec.message());
  }
  if (std::find(staged_.begin(), staged_.end(), marker) != staged_.end()) move(marker);
  committed_ = true;
  fs::remove_all(staging_, ec);
}

const std::vector<std::string>& DenseFiles() {
  static const std::vector<std::string> files = {
      "regulated.ply", "refined.ply",      "refined_mesh.ply", "regulated.pcd",
      "refined.pcd",   "dense_panels.svg", "dense_report.json"};
  return files;
}

const std::vector<std::string>& MapFolderFiles() {
  static const std::vector<std::string> files = [] {
    std::vector<std::string> f = {"regions.json",    "obstacles.ply",     "hulls.ply",
                                  "top_view.svg",    "truth.json",        "report.json",
                                  "path.json",       "top_view_path.svg", "eval.json",
                                  "trajectory.json", "trajectory.csv",    "trajectory_profile.svg"};
    f.insert(f.end(), DenseFiles().begin(), DenseFiles().end());
    return f;
  }();
  return files;
}

}  // namespace navspace::cli
