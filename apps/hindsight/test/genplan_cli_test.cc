// End-to-end tests of `hindsight train-vqvae` and `train-cvae`: tiny training
// runs of the real binary in a fresh temporary directory (cli_harness.h). The
// summary is measured on the checkpoint loaded back as "vqvae:<out>" /
// "cvae:<out>", so a run that prints it has used the sampler registry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using ::testing::HasSubstr;
using ::testing::Not;

// A model and a data set small enough for a test (about a second).
std::vector<std::string> TinyVqVae(const std::string& out, const std::string& seed = "0") {
  return {"train-vqvae", "--out",    out,  "--demos", "300", "--epochs",
          "2",           "--hidden", "16", "--seed",  seed,  "--quiet"};
}

// The stdout lines that do not depend on the machine's speed.
std::vector<std::string> WithoutTimings(const std::string& out) {
  std::vector<std::string> kept;
  for (const std::string& line : Lines(out))
    if (line.find("samples/s") == std::string::npos &&
        line.find(" s (one thread)") == std::string::npos)
      kept.push_back(line);
  return kept;
}

using GenplanCliTest = CliFixture;

TEST_F(GenplanCliTest, TrainVqVaeWritesACheckpointAndMeasuresItAsASampler) {
  const RunResult r = RunOk(TinyVqVae("v.pt"));
  EXPECT_EQ(r.err, "") << "--quiet: no progress";
  ASSERT_TRUE(fs::exists(Path("v.pt")));
  for (const auto& e : fs::directory_iterator(dir_))  // atomic writes leave no temp file
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp"))) << e.path();
  EXPECT_THAT(r.out, HasSubstr("parameters -> v.pt (hindsight.vqvae/1)"));
  EXPECT_THAT(r.out, HasSubstr("training: 300 demos, 2 epochs in"));
  EXPECT_THAT(r.out, HasSubstr("codes: purity "));
  EXPECT_THAT(r.out, HasSubstr("outcome frequencies, generator (exact) vs model"));
  for (const char* outcome : {"left/goal0", "straight/goal1", "right/goal1"})
    EXPECT_THAT(r.out, HasSubstr(outcome));
  EXPECT_THAT(r.out, HasSubstr("within-outcome spread"));
  EXPECT_THAT(r.out, HasSubstr("samples/s at S = 250"));
  // The marginal generator column is the exact left/goal0 frequency 0.3000.
  bool found = false;
  for (const std::string& line : Lines(r.out)) {
    const auto w = Words(line);
    if (!w.empty() && w[0] == "left/goal0") {
      ASSERT_GE(w.size(), 3u);
      EXPECT_EQ(w[1], "0.3000");
      found = true;
    }
  }
  EXPECT_TRUE(found) << r.out;
}

TEST_F(GenplanCliTest, ProgressPerEpochGoesToStderr) {
  std::vector<std::string> args = TinyVqVae("v.pt");
  args.pop_back();  // no --quiet
  const RunResult r = RunOk(args);
  EXPECT_THAT(r.err, HasSubstr("epoch 1/2  loss "));
  EXPECT_THAT(r.err, HasSubstr("epoch 2/2  loss "));
  EXPECT_THAT(r.err, HasSubstr("purity"));
  EXPECT_THAT(r.out, Not(HasSubstr("epoch 1/2")));
}

TEST_F(GenplanCliTest, SameSeedTrainsTheSameModelAndAnotherSeedDoesNot) {
  const RunResult a = RunOk(TinyVqVae("a.pt"));
  const RunResult b = RunOk(TinyVqVae("b.pt"));
  EXPECT_EQ(ReadFile(Path("a.pt")), ReadFile(Path("b.pt")));
  std::vector<std::string> sa = WithoutTimings(a.out), sb = WithoutTimings(b.out);
  ASSERT_FALSE(sa.empty());
  sa.erase(sa.begin());  // "model: N parameters -> a.pt"
  sb.erase(sb.begin());
  EXPECT_EQ(sa, sb);
  RunOk(TinyVqVae("c.pt", "1"));
  EXPECT_NE(ReadFile(Path("a.pt")), ReadFile(Path("c.pt")));
}

TEST_F(GenplanCliTest, TrainCvaeReportsGoalReachingPerBit) {
  const RunResult r = RunOk({"train-cvae", "--out", "c.pt", "--demos", "300", "--epochs", "3",
                             "--hidden", "16", "--latent", "2"});
  ASSERT_TRUE(fs::exists(Path("c.pt")));
  EXPECT_THAT(r.err, HasSubstr("epoch 3/3  loss "));
  EXPECT_THAT(r.out, HasSubstr("parameters -> c.pt (hindsight.cvae/1)"));
  EXPECT_THAT(r.out, HasSubstr("goal reaching"));
  EXPECT_THAT(r.out, HasSubstr("g_1"));
  EXPECT_THAT(r.out, HasSubstr("g_2"));
  EXPECT_THAT(r.out, HasSubstr("spread of the heading per step"));
  EXPECT_THAT(r.out, HasSubstr("samples/s at S = 500"));
}

TEST_F(GenplanCliTest, BadOptionsAreUsageErrors) {
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--epochs", "0"}), kUsageError,
                     {"--epochs 0: must be in [1, 100000]"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.txt"}), kUsageError, {"--out v.txt", ".pt"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--demos", "3"}), kUsageError,
                     {"--demos 3: must be in [6, 10000000]"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--lr", "0"}), kUsageError, {"--lr 0"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--code-noise", "2"}), kUsageError,
                     {"--code-noise 2"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--batch", "0"}), kUsageError,
                     {"--batch 0"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--hidden", "1"}), kUsageError,
                     {"--hidden 1"});
  ExpectOneLineError(Run({"train-vqvae"}), kUsageError, {"--out"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt", "--bogus"}), kUsageError, {"--bogus"});
  ExpectOneLineError(Run({"train-cvae", "--out", "c.pt", "--latent", "0"}), kUsageError,
                     {"--latent 0"});
  ExpectOneLineError(Run({"train-cvae", "--out", "c.pt", "--demos", "0"}), kUsageError,
                     {"--demos 0"});
  EXPECT_FALSE(fs::exists(Path("v.pt")));
  EXPECT_FALSE(fs::exists(Path("c.pt")));
}

TEST_F(GenplanCliTest, UnwritableOutputIsAnIoErrorBeforeTraining) {
  ExpectOneLineError(Run({"train-vqvae", "--out", "no-such-dir/v.pt", "--demos", "50"}), kIoError,
                     {"no-such-dir/v.pt: cannot write the checkpoint"});
  ExpectOneLineError(Run({"train-cvae", "--out", "no-such-dir/c.pt", "--demos", "50"}), kIoError,
                     {"no-such-dir/c.pt: cannot write the checkpoint"});
}

}  // namespace
}  // namespace hindsight
