// End-to-end tests of `hindsight perception` (docs/perception.md): the real
// binary with the perception-rules planner, in a fresh temporary directory
// (cli_harness.h).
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
using ::testing::StartsWith;

const std::vector<std::string> kConditions = {
    "obstacle_present/sensor_right", "obstacle_present/sensor_wrong",
    "obstacle_absent/sensor_right", "obstacle_absent/sensor_wrong"};

std::vector<std::string> Perception(std::vector<std::string> extra) {
  std::vector<std::string> args{"perception", "--planner", "perception-rules"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

class PerceptionCliTest : public CliFixture {};

TEST_F(PerceptionCliTest, WritesTheTableStepsAndFigureAndPrintsTheTables) {
  const RunResult r = RunOk(Perception(
      {"--samples", "200", "--out", "table.csv", "--steps", "steps.csv", "--figure", "fig.svg"}));
  // The score table: comment, header, one row per condition; low regret when
  // the sensor is right, high when it is wrong.
  const auto table = Lines(ReadFile(Path("table.csv")));
  ASSERT_EQ(table.size(), 6u);
  EXPECT_THAT(table[0], StartsWith("# hindsight.scores/1 "));
  EXPECT_THAT(table[0], HasSubstr("metrics=grm source=perception planner=perception_rules "
                                  "samples=200 seed=0 delta=0.1 bandwidth=scott likelihood=box"));
  EXPECT_EQ(table[1],
            "scene,grm_avg,grm_wst,executed_goal,collides,sensor_reading,true_reading,as_expected");
  for (int i = 0; i < 4; ++i) {
    const auto f = Split(table[2 + i], ',');
    ASSERT_EQ(f.size(), 8u) << table[2 + i];
    EXPECT_EQ(f[0], kConditions[i]);
    const double grm = std::stod(f[1]);
    if (i % 2 == 0) {
      EXPECT_LT(grm, 0.05) << f[0];
    } else {
      EXPECT_GT(grm, 0.5) << f[0];
    }
    EXPECT_EQ(f[7], "1") << f[0];  // as expected
  }
  // present/wrong: executed to g_1 (0), collides, read 0, truth 1.
  EXPECT_THAT(table[3], testing::EndsWith(",0,1,0,1,1"));
  EXPECT_THAT(table[5], testing::EndsWith(",1,0,1,0,1"));  // absent/wrong: to g_2, no collision

  const auto steps = Lines(ReadFile(Path("steps.csv")));
  ASSERT_EQ(steps.size(), 2u + 4 * 8);
  EXPECT_THAT(steps[0], StartsWith("# hindsight.steps/1 "));
  EXPECT_EQ(steps[1], "scene,replan,step,grm,exec_likelihood,best_likelihood");
  EXPECT_THAT(steps[2 + 8 + 3], StartsWith("obstacle_present/sensor_wrong,3,3,"));

  const std::string svg = ReadFile(Path("fig.svg"));
  EXPECT_THAT(svg, StartsWith("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_THAT(svg, testing::EndsWith("</svg>\n"));
  for (const auto& c : kConditions) EXPECT_THAT(svg, HasSubstr("<g id=\"" + c + "\">"));

  // stdout: the condition table, a blank line, the per-step table.
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 11u) << r.out;
  EXPECT_EQ(Words(lines[0]),
            (std::vector<std::string>{"condition", "reading", "truth", "grm_avg", "grm_wst", "goal",
                                      "collides", "as_expected"}));
  EXPECT_EQ(Words(lines[2]), (std::vector<std::string>{kConditions[1], "0", "1", Words(lines[2])[3],
                                                       Words(lines[2])[4], "g1", "yes", "yes"}));
  EXPECT_EQ(lines[5], "");
  EXPECT_THAT(lines[6], StartsWith("GRM per step"));
  EXPECT_EQ(Words(lines[7]).size(), 9u);  // condition + 8 steps
  EXPECT_THAT(r.err, HasSubstr("perception: planner perception_rules, 4 deployments x 2 x 200 "
                               "samples in"));
  EXPECT_THAT(r.err, HasSubstr("all as expected; table in table.csv, steps in steps.csv, figure "
                               "in fig.svg"));
}

TEST_F(PerceptionCliTest, ReplaysFromTheSeedAndWritesJson) {
  const std::vector<std::string> base = {"--samples", "50", "--quiet", "--seed", "5"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return Perception(a);
  };
  RunOk(with({"--out", "a.csv", "--steps", "a-steps.csv", "--figure", "a.svg", "--threads", "1"}));
  const RunResult r = RunOk(
      with({"--out", "b.json", "--steps", "b-steps.csv", "--figure", "b.svg", "--threads", "2"}));
  EXPECT_EQ(ReadFile(Path("a-steps.csv")), ReadFile(Path("b-steps.csv")));
  EXPECT_EQ(ReadFile(Path("a.svg")), ReadFile(Path("b.svg")));
  RunOk(Perception({"--samples", "50", "--quiet", "--seed", "6", "--out", "c.csv"}));
  EXPECT_NE(ReadFile(Path("a.csv")), ReadFile(Path("c.csv")));

  EXPECT_EQ(r.out, "");  // --quiet
  const std::string json = ReadFile(Path("b.json"));
  EXPECT_THAT(json, HasSubstr("\"format\":\"hindsight.scores/1\""));
  EXPECT_THAT(json, HasSubstr("\"scene\":\"obstacle_absent/sensor_wrong\""));
  // The same grm_avg in both formats (shortest round-trip doubles).
  const std::string grm = Split(Lines(ReadFile(Path("a.csv")))[2], ',')[1];
  EXPECT_THAT(json, HasSubstr("\"grm_avg\":" + grm));
}

TEST_F(PerceptionCliTest, TheOptionsReachTheStudy) {
  RunOk(Perception({"--samples", "50", "--quiet", "--delta", "0.2", "--bandwidth", "0.05",
                    "--likelihood", "logpdf", "--out", "t.csv"}));
  const auto table = Lines(ReadFile(Path("t.csv")));
  ASSERT_EQ(table.size(), 6u);
  EXPECT_THAT(table[0], HasSubstr("delta=0.2 bandwidth=fixed:0.05 likelihood=logpdf"));
  // Log-density regrets are in nats: the sensor-wrong ones sit near the
  // clipping floor's distance (> 5 nats), and still count as expected.
  const auto wrong = Split(table[3], ',');
  EXPECT_GT(std::stod(wrong[1]), 5.0);
  EXPECT_EQ(wrong[7], "1");
  // A threshold the results miss: reported, not an error.
  const RunResult r =
      RunOk(Perception({"--samples", "50", "--quiet", "--expect-high", "0.99", "--out", "u.csv"}));
  EXPECT_THAT(r.err, HasSubstr("2 of 4 NOT as expected"));
}

TEST_F(PerceptionCliTest, BadInputsGiveOneClearLine) {
  ExpectOneLineError(Run({"perception", "--out", "t.csv"}), kUsageError, {"--planner"});
  ExpectOneLineError(Run(Perception({})), kUsageError, {"--out"});
  ExpectOneLineError(Run({"perception", "--planner", "nosuch", "--out", "t.csv"}), kUsageError,
                     {"--planner nosuch", "unknown sampler", "perception-rules"});
  ExpectOneLineError(
      Run({"perception", "--planner", "socialnav-rules", "--out", "t.csv"}), kUsageError,
      {"--planner socialnav-rules", "human dims [human_heading_rad (angle)]", "expected none"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--samples", "0"})), kUsageError,
                     {"--samples 0: must be >= 1"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--delta", "0"})), kUsageError,
                     {"--delta 0: must be finite and > 0"});
  for (const std::string bad : {"0.1x", "-1"})
    ExpectOneLineError(Run(Perception({"--out", "t.csv", "--bandwidth", bad})), kUsageError,
                       {"--bandwidth " + bad, "must be scott or a fixed bandwidth"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--likelihood", "gauss"})), kUsageError,
                     {"--likelihood", "gauss"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--expect-low", "0.5"})), kUsageError,
                     {"--expect-high 0.25: must be finite and > --expect-low 0.5"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--figure-samples", "-1"})), kUsageError,
                     {"--figure-samples -1: must be >= 0"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--threads", "-2"})), kUsageError,
                     {"--threads -2"});
  ExpectOneLineError(Run(Perception({"--out", "t.txt"})), kUsageError,
                     {"--out t.txt: must end in .csv or .json"});
  ExpectOneLineError(Run(Perception({"--out", "t.csv", "--figure", "f.png"})), kUsageError,
                     {"--figure f.png: must end in .svg"});
  ExpectOneLineError(Run(Perception({"--out", "missing/t.csv"})), kIoError, {"missing/t.csv"});
  EXPECT_FALSE(fs::exists(Path("t.csv")));  // nothing written by a rejected command
}

}  // namespace
}  // namespace hindsight
