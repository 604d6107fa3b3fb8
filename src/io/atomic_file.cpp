#include "navspace/io/atomic_file.h"

#include "navspace/core/error.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace navspace {
namespace {

namespace fs = std::filesystem;

std::string TempPathFor(const std::string& final_path) {
  static std::atomic<unsigned long> counter{0};
  const fs::path p(final_path);
  const std::string name = "." + p.filename().string() + ".tmp." + std::to_string(::getpid()) +
                           "." + std::to_string(counter.fetch_add(1));
  return (p.parent_path() / name).string();
}

void RemoveQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace

AtomicFile::AtomicFile(std::string final_path) : final_path_(std::move(final_path)) {
  if (final_path_.empty()) throw OutputError("", "output path is empty");
  const fs::path parent = fs::path(final_path_).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw OutputError(final_path_, "cannot write: folder '" + parent.string() + "' does not exist");
  }
  if (fs::is_directory(final_path_, ec)) {
    throw OutputError(final_path_, "cannot write: the path is a folder");
  }
  temp_path_ = TempPathFor(final_path_);
  errno = 0;
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    const int err = errno;
    RemoveQuietly(temp_path_);
    throw OutputError(final_path_, std::string("cannot create temporary file '") + temp_path_ +
                                       "': " + (err != 0 ? std::strerror(err) : "unknown error"));
  }
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  try {
    if (out_.is_open()) out_.close();
  } catch (...) {
  }
  RemoveQuietly(temp_path_);
}

std::ostream& AtomicFile::stream() {
  NAVSPACE_DEMAND(!committed_, "AtomicFile::stream() after Commit() for " + final_path_);
  return out_;
}

void AtomicFile::Commit() {
  NAVSPACE_DEMAND(!committed_, "AtomicFile::Commit() called twice for " + final_path_);
  const auto fail = [this](const std::string& reason) {
    if (out_.is_open()) out_.close();
    RemoveQuietly(temp_path_);
    throw OutputError(final_path_, reason);
  };
  errno = 0;
  out_.flush();
  if (!out_)
    fail(std::string("write failed: ") + (errno != 0 ? std::strerror(errno) : "stream error"));
  out_.close();
  if (!out_)
    fail(std::string("closing failed: ") + (errno != 0 ? std::strerror(errno) : "stream error"));
  std::error_code ec;
  fs::rename(temp_path_, final_path_, ec);
  if (ec) fail("cannot rename '" + temp_path_ + "' to the final name: " + ec.message());
  committed_ = true;
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  file.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  file.Commit();
}

}  // namespace navspace
