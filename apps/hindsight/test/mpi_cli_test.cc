// `mpirun -np N hindsight score|simulate`: the same bytes as one process for
// every N (2, and 3 for uneven splits), and one clear line where a run under
// mpirun cannot be spread (no MPI in the build, a command that does not
// split). Skipped, with a line saying so, in a build without MPI.
#include <gtest/gtest.h>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight::cli_harness {
namespace {

using ::testing::HasSubstr;

#ifdef HINDSIGHT_MPIEXEC
// mpirun as root (CI) needs these two, and more ranks than cores --oversubscribe.
// LeakSanitizer is off for the MPI runs: Open MPI keeps memory past
// MPI_Finalize on purpose; the same commands run leak-checked as one process
// in every other test.
const std::vector<std::string> kMpiEnv = {
    "OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1",
    "OMPI_MCA_rmaps_base_oversubscribe=1", "ASAN_OPTIONS=detect_leaks=0"};

std::string Mpirun(int ranks) {
  return std::string(HINDSIGHT_MPIEXEC) + " -np " + std::to_string(ranks);
}

class MpiCliTest : public CliFixture {
 protected:
  RunResult RunRanks(int ranks, const std::vector<std::string>& args) const {
    return RunIn(dir_, args, kMpiEnv, Mpirun(ranks));
  }
};

TEST_F(MpiCliTest, SimulateWritesTheSameStoreOnAnyNumberOfRanks) {
  const std::vector<std::string> suite = {"simulate",  "--scenes", "7",       "--duration", "3",
                                          "--threads", "1",        "--quiet", "--out"};
  auto with_out = [&](const std::string& out) {
    std::vector<std::string> a = suite;
    a.push_back(out);
    return a;
  };
  RunOk(with_out("one.db"));
  for (const int ranks : {2, 3}) {
    const std::string out = "ranks" + std::to_string(ranks) + ".db";
    const RunResult r = RunRanks(ranks, with_out(out));
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    EXPECT_THAT(r.err, HasSubstr(std::to_string(ranks) + " ranks x 1 threads"));
    EXPECT_TRUE(ReadFile(Path("one.db")) == ReadFile(Path(out))) << ranks << " ranks";
  }
  // A resumed run across ranks adds only what is missing: the same store.
  RunOk({"simulate", "--scenes", "4", "--duration", "3", "--quiet", "--out", "resumed.db"});
  const RunResult r = RunRanks(3, with_out("resumed.db"));
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("(3 simulated, 4 already in the store)"));
  EXPECT_TRUE(ReadFile(Path("one.db")) == ReadFile(Path("resumed.db")));
}

TEST_F(MpiCliTest, ScoreWritesTheSameTablesOnAnyNumberOfRanks) {
  RunOk({"simulate", "--scenes", "5", "--duration", "3", "--quiet", "--out", "s.db"});
  const RunResult single =
      RunOk({"score", "s.db", "--closed-loop", "--out", "one.csv", "--steps", "one.json"});
  for (const int ranks : {2, 3}) {
    const std::string n = std::to_string(ranks);
    const RunResult r = RunRanks(ranks, {"score", "s.db", "--closed-loop", "--threads", "1",
                                         "--out", n + ".csv", "--steps", n + ".json"});
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    EXPECT_TRUE(ReadFile(Path("one.csv")) == ReadFile(Path(n + ".csv"))) << ranks;
    EXPECT_TRUE(ReadFile(Path("one.json")) == ReadFile(Path(n + ".json"))) << ranks;
    // Rank 0 alone prints the table, the same as one process.
    EXPECT_EQ(r.out, single.out);
  }
}

TEST_F(MpiCliTest, OtherCommandsSayTheyDoNotSplit) {
  RunOk({"example", "--out", "ex.db"});
  const RunResult r = RunRanks(2, {"render", "ex.db", "--out", "x.svg"});
  EXPECT_NE(r.exit_code, kOk);
  EXPECT_THAT(r.err, HasSubstr("hindsight: error: render does not run across ranks (2 under "
                               "mpirun): only score and simulate do"));
  EXPECT_FALSE(fs::exists(Path("x.svg")));
}

TEST_F(MpiCliTest, ABuildWithoutMpiSaysSoInOneLine) {
  // The same program without hindsight-mpi beside it.
  fs::copy_file(HINDSIGHT_CLI, Path("hindsight"));
  fs::permissions(Path("hindsight"), fs::perms::owner_all);
  const std::string command = "cd " + ShellQuote(dir_.string()) +
                              " && env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                              "ASAN_OPTIONS=detect_leaks=0 OMPI_MCA_rmaps_base_oversubscribe=1 " +
                              Mpirun(2) + " ./hindsight score x.db 2>err.txt";
  const int status = std::system(command.c_str());
  EXPECT_NE(status, 0);
  const std::string err = ReadFile(Path("err.txt"));
  EXPECT_THAT(err, HasSubstr("hindsight: error: started by mpirun with 2 ranks, but this build "
                             "has no MPI support"));
}

#else
TEST(MpiCliTest, Skipped) {
  GTEST_SKIP() << "this build has no MPI (install libopenmpi-dev openmpi-bin and reconfigure): "
                  "the mpirun tests do not run";
}
#endif

}  // namespace
}  // namespace hindsight::cli_harness
