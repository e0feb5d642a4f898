// Issue 14 item 4: what the tool does when the machine says no — a full
// disk (a small tmpfs), a folder it may not write, a store that is a folder,
// a missing parent folder. Every case: one line, exit 1, nothing
// half-written and a file already there left as it was.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cli_harness.h"

namespace hindsight::cli_harness {
namespace {

using ::testing::HasSubstr;

// The commands that write, each writing below `dst`.
std::vector<std::vector<std::string>> Writers(const std::string& dst) {
  return {{"score", "s.db", "--out", dst + "/t.csv", "--steps", dst + "/st.csv"},
          {"export", "s.db", "--out", dst + "/x.jsonl"},
          {"import", "x.jsonl", "--store", dst + "/n.db"},
          {"example", "--out", dst + "/e.jsonl", "--scenes", "1", "--duration", "2", "--candidates",
           "3", "--horizon", "5", "--humans", "2"}};
}

class ResourcesCliTest : public CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    RunOk({"example", "--out", "s.db", "--scenes", "2", "--duration", "2", "--candidates", "3",
           "--horizon", "5", "--humans", "2"});
    RunOk({"export", "s.db", "--out", "x.jsonl"});
  }

  void TearDown() override {
    if (!mounted_.empty()) ::umount2(mounted_.c_str(), MNT_DETACH);  // a failed test's
    CliFixture::TearDown();
  }

  fs::path mounted_;  ///< a tmpfs still mounted

  // The files below `folder`, names only.
  std::vector<std::string> Files(const std::string& folder) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(Path(folder))) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
};

TEST_F(ResourcesCliTest, AMissingParentFolderIsOneLine) {
  for (const auto& args : Writers("nope/deeper")) {
    SCOPED_TRACE(args[0]);
    ExpectOneLineError(Run(args), kIoError, {"nope/deeper/"});
  }
  EXPECT_FALSE(fs::exists(Path("nope")));
  ExpectOneLineError(Run({"import", "x.jsonl", "--store", "nope/n.db"}), kIoError,
                     {"nope/n.db: cannot create the store: there is no folder nope"});
}

TEST_F(ResourcesCliTest, AStoreThatIsAFolderIsOneLine) {
  fs::create_directory(Path("adir"));
  ExpectOneLineError(Run({"import", "x.jsonl", "--store", "adir"}), kIoError,
                     {"adir: is a directory, not a store file"});
  for (const char* command : {"check", "export"})
    ExpectOneLineError(Run({command, "adir"}), kIoError, {"adir: is a directory"});
  // Without a .db name, score reads a file of scenes: a folder is not one.
  ExpectOneLineError(Run({"score", "adir"}), kIoError,
                     {"adir: is a directory, not a file of scenes"});
  EXPECT_TRUE(fs::is_empty(Path("adir")));
}

TEST_F(ResourcesCliTest, AFolderItMayNotWriteIsOneLine) {
  fs::create_directory(Path("ro"));
  WriteFile(Path("ro/t.csv"), "keep\n");
  fs::permissions(Path("ro"), fs::perms::owner_read | fs::perms::owner_exec |
                                  fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  // root writes anywhere: run as nobody then (setpriv, util-linux).
  const std::string as =
      ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : "";
  if (::geteuid() == 0) {
    fs::permissions(dir_, fs::perms::all, fs::perm_options::add);
    if (RunIn(dir_, {"--version"}, {}, as).exit_code != kOk)
      GTEST_SKIP() << "the user nobody cannot run " << HINDSIGHT_CLI
                   << " (a folder above it is private): the read-only case runs as nobody";
  }
  for (const auto& args : Writers("ro")) {
    SCOPED_TRACE(args[0]);
    ExpectOneLineError(RunIn(dir_, args, {}, as), kIoError, {"ro/", "Permission denied"});
  }
  EXPECT_EQ(Files("ro"), std::vector<std::string>{"t.csv"});
  EXPECT_EQ(ReadFile(Path("ro/t.csv")), "keep\n");
  fs::permissions(Path("ro"), fs::perms::owner_all, fs::perm_options::add);
}

// A 64 KiB tmpfs filled up: needs the right to mount (root); skipped
// otherwise, with the reason.
TEST_F(ResourcesCliTest, AFullDiskIsOneLineAndLeavesTheOldFile) {
  const fs::path full = Path("full");
  fs::create_directory(full);
  if (::mount("tmpfs", full.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                 << "): the full-disk case needs root";
  mounted_ = full;
  WriteFile(full / "t.csv", "keep\n");
  {
    std::ofstream filler(full / "filler", std::ios::binary);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
  }
  for (const auto& args : Writers("full")) {
    SCOPED_TRACE(args[0]);
    const RunResult r = Run(args);
    ExpectOneLineError(r, kIoError, {"full/"});
    EXPECT_THAT(r.err, ::testing::AnyOf(HasSubstr("No space left on device"),
                                        HasSubstr("database or disk is full")));
  }
  EXPECT_EQ(Files("full"), (std::vector<std::string>{"filler", "t.csv"}));
  EXPECT_EQ(ReadFile(full / "t.csv"), "keep\n");
  EXPECT_EQ(::umount(full.c_str()), 0) << std::strerror(errno);
  mounted_.clear();
}

}  // namespace
}  // namespace hindsight::cli_harness
