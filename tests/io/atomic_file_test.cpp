#include "navspace/io/atomic_file.h"

#include "io/io_test_util.h"
#include "navspace/core/error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace navspace {
namespace {

namespace fs = std::filesystem;
using test::Join;
using test::TestDir;
using test::WriteFile;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t FileCount(const std::string& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, UncommittedLeavesNoFinalAndNoTemporaryFile) {
  const std::string dir = TestDir();
  const std::string path = Join(dir, "report.json");
  std::string temp;
  {
    AtomicFile f(path);
    f.stream() << "{\"half\": ";
    temp = f.temp_path();
    EXPECT_TRUE(fs::exists(temp));
    EXPECT_EQ(fs::path(temp).parent_path(), fs::path(dir));  // same folder: rename is atomic
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(FileCount(dir), 0u);
}

TEST(AtomicFile, ExceptionBeforeCommitLeavesThePreviousVersion) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "regions.json"), "previous run");
  try {
    AtomicFile f(path);
    f.stream() << "partial";
    throw std::runtime_error("stage failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(Slurp(path), "previous run");
  EXPECT_EQ(FileCount(dir), 1u);
}

TEST(AtomicFile, CommitReplacesAnExistingFile) {
  const std::string dir = TestDir();
  const std::string path = WriteFile(Join(dir, "hulls.ply"), "old contents that are longer");
  AtomicFile f(path);
  f.stream() << "new";
  EXPECT_EQ(Slurp(path), "old contents that are longer");  // untouched until Commit
  f.Commit();
  EXPECT_EQ(Slurp(path), "new");
  EXPECT_FALSE(fs::exists(f.temp_path()));
  EXPECT_EQ(FileCount(dir), 1u);
}

TEST(AtomicFile, TwoWritersOfOneNameUseDifferentTemporaries) {
  const std::string dir = TestDir();
  const std::string path = Join(dir, "a.txt");
  AtomicFile a(path), b(path);
  EXPECT_NE(a.temp_path(), b.temp_path());
  a.stream() << "a";
  b.stream() << "b";
  a.Commit();
  b.Commit();
  EXPECT_EQ(Slurp(path), "b");
  EXPECT_EQ(FileCount(dir), 1u);
}

TEST(AtomicFile, UnwritablePlacesAreOutputErrors) {
  const std::string dir = TestDir();
  NAVSPACE_EXPECT_THROW_MESSAGE(AtomicFile(Join(Join(dir, "nope"), "x.txt")), OutputError,
                                "nope/x.txt: cannot write: folder '.*nope' does not exist");
  NAVSPACE_EXPECT_THROW_MESSAGE(AtomicFile{dir}, OutputError, "cannot write: the path is a folder");
  NAVSPACE_EXPECT_THROW_MESSAGE(AtomicFile(""), OutputError, "output path is empty");
  EXPECT_EQ(FileCount(dir), 0u);
}

TEST(AtomicFile, WriteTextFileAtomically) {
  const std::string dir = TestDir();
  const std::string path = Join(dir, "t.txt");
  WriteTextFileAtomically(path, std::string("line 1\nline 2\0binary", 20));
  EXPECT_EQ(Slurp(path), std::string("line 1\nline 2\0binary", 20));
  WriteTextFileAtomically(path, "");
  EXPECT_EQ(Slurp(path), "");
  EXPECT_EQ(FileCount(dir), 1u);
}

}  // namespace
}  // namespace navspace
