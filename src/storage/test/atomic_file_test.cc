#include "storage/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.h"

namespace hindsight {
namespace {

std::filesystem::path TempDir() {
  auto d =
      std::filesystem::temp_directory_path() /
      ("hindsight_atomic_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(d);
  return d;
}

TEST(AtomicFileTest, WritesAndReplacesWholeFiles) {
  const auto dir = TempDir();
  const std::string path = (dir / "a.txt").string();
  WriteFileAtomically(path, "first version, longer than the second");
  WriteFileAtomically(path, "second");
  EXPECT_EQ(ReadWholeFile(path), "second");
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

// Issue 14: an output that fails half way (a full disk, an error while its
// content is produced) must not leave a truncated file over a good one.
TEST(AtomicFileTest, AWriterGivenUpLeavesThePreviousFileAndNoTemporary) {
  const auto dir = TempDir();
  const std::string path = (dir / "scores.csv").string();
  WriteFileAtomically(path, "the good table\n");
  {
    AtomicFileWriter out(path);
    out.stream() << "half of a new tab";
    // destroyed without Commit(), as when the code producing it throws
  }
  EXPECT_EQ(ReadWholeFile(path), "the good table\n");
  {
    AtomicFileWriter out(path);
    out.stream() << "first part, ";
    out.stream() << "second part";
    out.Commit();
    EXPECT_THROW(out.Commit(), IoError);  // once only
  }
  EXPECT_EQ(ReadWholeFile(path), "first part, second part");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

// Issue 14 item 3: a writer killed with SIGKILL leaves "<path>.tmp.<pid>";
// the next writer of the path removes it, not a running writer's.
TEST(AtomicFileTest, TheNextWriterRemovesTheTemporaryOfAKilledOne) {
  const auto dir = TempDir();
  const std::string path = (dir / "tables.json").string();
  const pid_t dead = ::fork();  // a process that has ended (and been reaped)
  if (dead == 0) ::_exit(0);
  ASSERT_GT(dead, 0);
  ::waitpid(dead, nullptr, 0);
  const std::string killed = path + ".tmp." + std::to_string(dead);
  const std::string running = path + ".tmp." + std::to_string(::getppid());
  const std::string other = (dir / "scores.csv").string() + ".tmp." + std::to_string(dead);
  for (const std::string& f : {killed, running, other}) WriteFileAtomically(f, "half");
  WriteFileAtomically(path, "whole");
  EXPECT_EQ(ReadWholeFile(path), "whole");
  EXPECT_FALSE(std::filesystem::exists(killed));
  EXPECT_TRUE(std::filesystem::exists(running));  // its writer may still rename it
  EXPECT_TRUE(std::filesystem::exists(other));    // another file's
  EXPECT_EQ(RemoveStaleTemporaries(path), 0);
  EXPECT_EQ(RemoveStaleTemporaries((dir / "scores.csv").string()), 1);
  EXPECT_EQ(RemoveStaleTemporaries((dir / "missing" / "x").string()), 0);  // never throws
  std::filesystem::remove_all(dir);
}

TEST(AtomicFileTest, MissingFolderIsAnIoErrorNamingThePath) {
  try {
    WriteFileAtomically("/nonexistent-folder-hindsight/x.txt", "x");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-hindsight/x.txt"), std::string::npos);
  }
  EXPECT_THROW(ReadWholeFile("/nonexistent-folder-hindsight/x.txt"), IoError);
}

}  // namespace
}  // namespace hindsight
