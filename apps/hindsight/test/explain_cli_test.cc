// End-to-end tests of `hindsight explain` (and the flags it adds to score
// --steps, render and report): the real binary on a small simulated store,
// the example store and hand-edited JSON logs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using ::testing::HasSubstr;
using ::testing::Not;

class ExplainCliTest : public CliFixture {
 protected:
  // Two simulated scenes (stopped_truck-0000, intersection-0001, 6 s each)
  // and three example scenes.
  static void SetUpTestSuite() {
    store_dir_ = new fs::path(fs::temp_directory_path() /
                              ("hindsight_explain_cli_test-" + std::to_string(getpid())));
    fs::remove_all(*store_dir_);
    fs::create_directories(*store_dir_);
    RunResult r =
        RunIn(*store_dir_, {"simulate", "--suite", "default", "--scenes", "2", "--duration", "6",
                            "--predictor", "idm", "--out", "sim.db", "--quiet"});
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    r = RunIn(*store_dir_, {"example", "--out", "demo.db", "--scenes", "3"});
    ASSERT_EQ(r.exit_code, kOk) << r.err;
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*store_dir_, ignored);
    delete store_dir_;
  }
  static std::string At(const std::string& name) { return (*store_dir_ / name).string(); }
  static fs::path* store_dir_;
};
fs::path* ExplainCliTest::store_dir_ = nullptr;

TEST_F(ExplainCliTest, SimulatedSceneSplitsAndReplansCausally) {
  const RunResult r =
      RunOk({"explain", At("sim.db"), "--scene", "stopped_truck-0000", "--json", "e.json"});
  EXPECT_THAT(r.out, HasSubstr("explain: scene stopped_truck-0000, step "));
  EXPECT_THAT(r.out, HasSubstr("RM split (best - executed"));
  EXPECT_THAT(r.out, HasSubstr("ego progress"));
  EXPECT_THAT(r.out, HasSubstr("nothing corrected: the logged candidates and choice, exactly"));
  const nlohmann::json j = nlohmann::json::parse(ReadFile(Path("e.json")));
  EXPECT_EQ(j["format"], "hindsight.explain/1");
  ASSERT_EQ(j["scenes"].size(), 1u);
  const auto& s = j["scenes"][0];
  EXPECT_EQ(s["scene"], "stopped_truck-0000");
  EXPECT_EQ(s["causal"]["reproduced"], true);
  ASSERT_GT(s["rm"].get<double>(), 0.0);  // a replan with regret (step 40 at this seed)
  // The terms sum to RM (the float32 score's RM within its 1e-5).
  double sum = s["lane_term"].get<double>() + s["progress_term"].get<double>() +
               s["control_term"].get<double>();
  for (const auto& a : s["agents"]) sum += a["rm_term"].get<double>();
  EXPECT_NEAR(sum, s["rm"].get<double>(),
              1e-5 * std::max(1.0, std::abs(s["r_best"].get<double>())));
}

TEST_F(ExplainCliTest, StepTopAndNoCausal) {
  RunResult r = RunOk(
      {"explain", At("sim.db"), "--scene", "intersection-0001", "--step", "0", "--no-causal"});
  EXPECT_THAT(r.out, HasSubstr("step 0 (replan 0)"));
  EXPECT_THAT(r.out, HasSubstr("causal re-plan: skipped (not asked for (--no-causal))"));
  r = RunOk({"explain", At("sim.db"), "--top", "2"});
  EXPECT_THAT(r.out, HasSubstr("explain: 2 replans;"));
}

TEST_F(ExplainCliTest, ExampleStoreHasNoCausalPart) {
  const RunResult r = RunOk({"explain", At("demo.db"), "--scene", "cut-in-0002"});
  EXPECT_THAT(r.out, HasSubstr("causal re-plan: skipped (scene \"cut-in-0002\": not a log of "
                               "hindsight simulate"));
}

TEST_F(ExplainCliTest, ErrorLines) {
  ExpectOneLineError(Run({"explain", At("sim.db"), "--scene", "nope"}), kInvalidInput,
                     {"no scene \"nope\"; known: "});
  ExpectOneLineError(Run({"explain", At("sim.db"), "--scene", "stopped_truck-0000", "--step", "3"}),
                     kInvalidInput, {"--step 3 is not a replan step; nearest replan steps: "});
  ExpectOneLineError(Run({"explain", At("sim.db")}), kUsageError,
                     {"give --scene ID (optionally --step N) or --top N"});
  // A log without predictions.
  nlohmann::json doc =
      nlohmann::json::parse(ReadFile(SourcePath("docs/examples/minimal_scene.json")));
  for (auto& r : doc["replans"]) r.erase("predictions");
  WriteFile(Path("bare.json"), doc.dump());
  ExpectOneLineError(Run({"explain", (Path("bare.json")).string(), "--scene", "minimal-0001"}),
                     kInvalidInput, {"scene \"minimal-0001\" has no predictions"});
}

TEST_F(ExplainCliTest, ScoreStepsRenderAndReport) {
  RunOk({"score", At("sim.db"), "--quiet", "--out", "s.csv", "--steps", "steps.csv"});
  const std::vector<std::string> lines = Lines(ReadFile(Path("steps.csv")));
  ASSERT_GT(lines.size(), 2u);
  EXPECT_THAT(lines[1], ::testing::EndsWith(",trfd_flag,top_agent,top_share"));
  EXPECT_EQ(Split(lines[1], ',')[8], "ade");  // scripts/main.sh reads $9: ade stays there
  // The example store's scenes have regret with a responsible agent (the
  // short simulated ones may have none).
  RunOk({"score", At("demo.db"), "--quiet", "--out", "d.csv"});
  RunOk({"explain", At("demo.db"), "--top", "3", "--json", "e.json"});
  RunOk({"report", At("demo.db"), "--scores", "d.csv", "--explain", "e.json", "--no-renders",
         "--out", "r.html"});
  const std::string html = ReadFile(Path("r.html"));
  EXPECT_THAT(html, HasSubstr("<section id=\"explain\">"));
  EXPECT_THAT(html, HasSubstr("<td>cut-in-0002</td>"));
  const nlohmann::json j = nlohmann::json::parse(ReadFile(Path("e.json")));
  const auto& s = j["scenes"][0];
  ASSERT_TRUE(s["top_agent"].is_string()) << s.dump();  // the highest-GRM replan has one
  RunOk({"render", At("demo.db"), "--scene", s["scene"], "--step",
         std::to_string(s["step"].get<long long>()), "--explain", "--out", "x.svg"});
  const std::string svg = ReadFile(Path("x.svg"));
  EXPECT_THAT(svg, HasSubstr("class=\"rs\""));
  EXPECT_THAT(svg, HasSubstr(">" + s["top_agent"].get<std::string>() + " · "));  // its label
  EXPECT_THAT(svg, HasSubstr("% of RM"));
  RunOk({"render", At("demo.db"), "--scene", s["scene"], "--step",
         std::to_string(s["step"].get<long long>()), "--out", "y.svg"});
  EXPECT_THAT(ReadFile(Path("y.svg")), Not(HasSubstr("class=\"rs\"")));  // only when asked
  ExpectOneLineError(Run({"report", At("sim.db"), "--scores", "s.csv", "--explain", "s.csv",
                          "--no-renders", "--out", "r2.html"}),
                     kInvalidInput, {"not a hindsight.explain/1 file"});
}

}  // namespace
}  // namespace hindsight
