// End-to-end test of `hindsight casestudy`: the real binary on a tiny
// configuration (6 scenes of 4 s, a tiny predictor, one epoch, one seed, one
// replicate), in a fresh temporary directory (cli_harness.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using ::testing::HasSubstr;

class CaseStudyCliTest : public CliFixture {};

TEST_F(CaseStudyCliTest, RunsTheStudyAndResumesIt) {
  RunOk({"simulate", "--behavior", "source", "--predictor", "cv", "--scenes", "3", "--duration",
         "4", "--quiet", "--no-replans", "--out", "src.db"});
  RunOk({"train-predictor", "--data", "src.db", "--epochs", "1", "--val-fraction", "0.3",
         "--d-model", "16", "--hidden", "32", "--layers", "1", "--modes", "3", "--out", "base.pt"});
  const std::vector<std::string> study = {
      "casestudy", "--model",        "base.pt", "--source-data", "src.db", "--out",
      "study",     "--scenes",       "6",       "--duration",    "4",      "--top",
      "0.34",      "--holdout-high", "1",       "--holdout-low", "1",      "--set-size",
      "2",         "--dose",         "0,1,2",   "--seeds",       "1",      "--epochs",
      "1",         "--replicates",   "1",       "--bootstrap",   "100",    "--no-ablations"};
  RunResult r = RunOk(study);
  EXPECT_THAT(r.out, HasSubstr("-> study/tables.json"));
  EXPECT_THAT(r.err, HasSubstr("casestudy: tail:"));
  for (const char* f : {"tables.json", "tables.md", "deploy.db", "scores.csv", "split.json",
                        "options.json", "models/high-s1.pt", "redeploy/base-r0.db"})
    EXPECT_TRUE(fs::exists(Path(std::string("study/") + f))) << f;
  std::ifstream in(Path("study/tables.json"));
  const nlohmann::json t = nlohmann::json::parse(in);
  // Base + Low, Random, High, All + the dose mix of 1 (the pool's 2 flagged
  // scenes fill the High set: no flagged-only variant), 2 held-out scenes.
  EXPECT_EQ(t["rows"].size(), 6u * 2);
  std::ifstream md(Path("study/tables.md"));
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("Table 2"));
  EXPECT_THAT(text, HasSubstr("not testable at this N"));  // one scene per group

  // The rerun reuses everything.
  r = RunOk(study);
  EXPECT_THAT(r.err, HasSubstr("fine-tune done"));
  EXPECT_THAT(r.err, HasSubstr("(0 run, "));

  // Other options in the same folder: one line, exit 3.
  std::vector<std::string> other = study;
  other.push_back("--lr");
  other.push_back("0.01");
  r = Run(other);
  EXPECT_EQ(r.exit_code, kInvalidInput);
  EXPECT_THAT(r.err, HasSubstr("holds a case study with other options"));

  r = Run({"casestudy", "--model", "base.pt", "--out", "x", "--replicates", "0"});
  EXPECT_EQ(r.exit_code, kUsageError);
  EXPECT_THAT(r.err, HasSubstr("casestudy: --replicates 0: must be in [1, 1000]"));
}

}  // namespace
}  // namespace hindsight
