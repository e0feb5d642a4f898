// End-to-end tests of `hindsight socialnav simulate|score|render|export`: each
// test runs the real binary (HINDSIGHT_CLI) in a fresh temporary directory. A
// store of the three cases and four random deployments (60 samples each,
// socialnav-rules) is simulated and scored once for the suite.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <system_error>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"
#include "core/test/real_data_dir.h"
#include "report/test/xml_check.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// How often the literal `needle` occurs in `text`.
int Count(const std::string& text, const std::string& needle) {
  const std::regex literal(
      std::regex_replace(needle, std::regex(R"([\^$.|?*+()\[\]{}\\])"), R"(\$&)"));
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), literal),
                                        std::sregex_iterator()));
}

// The first `lines` lines of the real data file `from` (relative to
// $HINDSIGHT_DATA_DIR, core/test/real_data_dir.h; cut at run time, never copied).
// Only for tests that start with HINDSIGHT_SKIP_WITHOUT_REAL_DATA().
void CutExcerpt(const std::string& from, const fs::path& to, int lines) {
  const auto data = ::hindsight::testing::RealDataDir();
  ASSERT_TRUE(data.has_value()) << ::hindsight::testing::RealDataSkipMessage();
  std::ifstream in(*data / from);
  ASSERT_TRUE(in.good()) << from;
  fs::create_directories(to.parent_path());
  std::ofstream out(to);
  std::string line;
  for (int i = 0; i < lines && std::getline(in, line); ++i) out << line << '\n';
}

class SocialNavCliTest : public CliFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("hindsight_socialnav_cli_test-" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const RunResult r =
        RunIn(*dir_, {"socialnav", "simulate", "--planner", "socialnav-rules", "--out", "sn.db",
                      "--cases", "--random", "4", "--samples", "60", "--seed", "3"});
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    simulate_out_ = new std::string(r.out);
    const RunResult s = RunIn(*dir_, {"socialnav", "score", "sn.db", "--planner", "socialnav-rules",
                                      "--out", "scores.csv", "--steps", "steps.csv"});
    ASSERT_EQ(s.exit_code, kOk) << s.err;
    score_out_ = new std::string(s.out);
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*dir_, ignored);
    delete dir_;
    delete simulate_out_;
    delete score_out_;
  }
  static std::string Shared(const std::string& name) { return (*dir_ / name).string(); }

  static fs::path* dir_;
  static std::string* simulate_out_;
  static std::string* score_out_;
};
fs::path* SocialNavCliTest::dir_ = nullptr;
std::string* SocialNavCliTest::simulate_out_ = nullptr;
std::string* SocialNavCliTest::score_out_ = nullptr;

TEST_F(SocialNavCliTest, SimulateThenScoreWritesTheTablesAndSummarises) {
  EXPECT_THAT(*simulate_out_, HasSubstr("group   deployments  mispredicted  close_proximity"));
  // The per-kind summary and the three cases, close proximity highest.
  const std::vector<std::string> lines = Lines(*score_out_);
  ASSERT_GE(lines.size(), 9u);
  EXPECT_THAT(lines[0], StartsWith("group"));
  EXPECT_THAT(lines[0], HasSubstr("oos_frac  mean_grm  max_grm"));
  EXPECT_EQ(Words(lines[1])[0], "case");
  EXPECT_EQ(Words(lines[1])[1], "3");
  EXPECT_EQ(Words(lines[2])[0], "random");
  EXPECT_EQ(Words(lines[3])[0], "all");
  std::map<std::string, std::vector<std::string>> cases;
  for (std::size_t i = 5; i < lines.size(); ++i) cases[Words(lines[i])[0]] = Words(lines[i]);
  ASSERT_EQ(cases.size(), 4u);                         // the header and three cases
  EXPECT_EQ(cases["close-proximity"][3], "straight");  // predicted
  EXPECT_EQ(cases["close-proximity"][4], "right");     // actual
  EXPECT_EQ(cases["close-proximity"][6], "yes");       // close proximity
  EXPECT_GT(std::stod(cases["close-proximity"][1]), std::stod(cases["nominal"][1]));
  EXPECT_GT(std::stod(cases["close-proximity"][1]), std::stod(cases["harmless-misprediction"][1]));

  const std::vector<std::string> csv = Lines(ReadFile(Shared("scores.csv")));
  ASSERT_EQ(csv.size(), 2u + 7u);
  EXPECT_THAT(csv[0], StartsWith("# hindsight.scores/1 "));
  EXPECT_THAT(csv[0], HasSubstr("source=sn.db planner=socialnav-rules candidates=samples "
                                "delta=0.1 bandwidth=scott likelihood=box"));
  EXPECT_THAT(csv[1], StartsWith("scene,grm_avg,grm_wst,grm_avg_in_support,out_of_support,"));
  EXPECT_THAT(csv[2], StartsWith("case-nominal,"));
  EXPECT_THAT(csv[8], StartsWith("random-0003,"));
  const std::vector<std::string> steps = Lines(ReadFile(Shared("steps.csv")));
  ASSERT_EQ(steps.size(), 2u + 7u * 6u);
  EXPECT_THAT(steps[1], StartsWith("scene,replan,step,grm,exec_likelihood,best_likelihood,"));
  EXPECT_THAT(steps[7], StartsWith("case-nominal,0,5,"));
}

TEST_F(SocialNavCliTest, SimulateAndScoreReplayBitForBit) {
  RunOk({"socialnav", "simulate", "--planner", "socialnav-rules", "--out", "again.db", "--cases",
         "--random", "4", "--samples", "60", "--seed", "3", "--threads", "1", "--quiet"});
  RunOk({"socialnav", "export", Shared("sn.db"), "--out", "a.jsonl"});
  RunOk({"socialnav", "export", "again.db", "--out", "b.jsonl"});
  const std::string a = ReadFile(Path("a.jsonl"));
  EXPECT_EQ(a, ReadFile(Path("b.jsonl")));
  EXPECT_EQ(Count(a, "\"format\":\"hindsight.socialnav/1\""), 7);
  EXPECT_EQ(nlohmann::json::parse(Lines(a)[0])["id"], "case-nominal");
  RunOk({"socialnav", "score", "again.db", "--out", "again.csv", "--threads", "1", "--quiet"});
  // The tables differ only in the store named on the source line.
  std::string theirs = ReadFile(Shared("scores.csv")), ours = ReadFile(Path("again.csv"));
  theirs.replace(theirs.find("source=sn.db"), 12, "source=X");
  ours.replace(ours.find("source=again.db"), 15, "source=X");
  EXPECT_EQ(theirs, ours);
}

TEST_F(SocialNavCliTest, RenderDrawsTheChosenDeploymentsSideBySide) {
  const RunResult r = RunOk({"socialnav", "render", Shared("sn.db"), "--scene",
                             "case-nominal,close-proximity", "--out", "fig.svg"});
  EXPECT_THAT(r.err, HasSubstr("socialnav render: 2 deployment(s) to fig.svg"));
  const std::string svg = ReadFile(Path("fig.svg"));
  const auto xml = testing::CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(Count(svg, "class=\"panel\""), 2);
  EXPECT_EQ(Count(svg, "class=\"sample-robot goal-"), 120);
  EXPECT_EQ(Count(svg, "class=\"close-proximity\""), 1);
  EXPECT_THAT(xml.text, HasSubstr("case: nominal"));
  EXPECT_THAT(xml.text, HasSubstr("case: close-proximity"));
  ExpectOneLineError(
      Run({"socialnav", "render", Shared("sn.db"), "--scene", "case-x", "--out", "x.svg"}),
      kInvalidInput, {"no deployment \"case-x\" (known: \"case-nominal\", ", "(7 deployments)"});
}

TEST_F(SocialNavCliTest, RealPedestriansGoThroughTheHardwarePath) {
  HINDSIGHT_SKIP_WITHOUT_REAL_DATA();
  CutExcerpt("citr/vci_front/front_interaction_01_traj_ped_filtered.csv",
             Path("data/citr/front_01_traj_ped_filtered.csv"), 1 + 3 * 206);
  CutExcerpt("eth_ucy/biwi_hotel.txt", Path("data/eth_ucy/hotel.txt"), 1500);
  // ETH/UCY is 2.5 Hz: refused without the explicit flag ...
  ExpectOneLineError(Run({"socialnav", "simulate", "--planner", "socialnav-rules", "--out",
                          "real.db", "--tracks", Path("data").string(), "--samples", "60"}),
                     kUsageError,
                     {"eth_ucy/hotel.txt is recorded at 2.5 Hz", "pass --interpolation linear"});
  EXPECT_FALSE(fs::exists(Path("real.db")));
  // ... with it, both sources; the summary reports each.
  const RunResult r =
      RunOk({"socialnav", "simulate", "--planner", "socialnav-rules", "--out", "real.db",
             "--tracks", Path("data").string(), "--interpolation", "linear", "--samples", "60"});
  EXPECT_THAT(r.out, HasSubstr("real:citr "));
  EXPECT_THAT(r.out, HasSubstr("real:eth_ucy/hotel "));
  RunOk({"socialnav", "export", "real.db", "--out", "real.jsonl"});
  const std::vector<std::string> docs = Lines(ReadFile(Path("real.jsonl")));
  ASSERT_GE(docs.size(), 3u);
  const nlohmann::json first = nlohmann::json::parse(docs[0]);  // CITR comes first
  EXPECT_EQ(first["kind"], "real");
  EXPECT_EQ(first["track"]["recording"], "citr_pedestrian");
  EXPECT_EQ(first["track"]["interpolation"], "none");
  EXPECT_EQ(first["context"]["robot_goal"], 0);
  EXPECT_EQ(nlohmann::json::parse(docs[1])["context"]["robot_goal"], 1);  // alternate
  const nlohmann::json last = nlohmann::json::parse(docs.back());
  EXPECT_EQ(last["track"]["recording"], "eth_ucy");
  EXPECT_EQ(last["track"]["interpolation"], "linear");
  const RunResult s = RunOk({"socialnav", "score", "real.db", "--out", "real.csv"});
  EXPECT_THAT(s.out, HasSubstr("real:eth_ucy/hotel "));
  EXPECT_THAT(ReadFile(Path("real.csv")), HasSubstr("\nreal/eth_ucy/hotel/"));
}

TEST_F(SocialNavCliTest, ErrorsAreOneLineWithTheDocumentedExitCode) {
  const std::vector<std::string> simulate{"socialnav", "simulate", "--out", "x.db", "--cases"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = simulate;
    a.insert(a.end(), extra.begin(), extra.end());
    return Run(a);
  };
  ExpectOneLineError(with({"--planner", "nosuch"}), kUsageError,
                     {"--planner nosuch: unknown sampler", "socialnav-rules"});
  ExpectOneLineError(with({"--planner", "perception-rules"}), kUsageError,
                     {"--planner perception-rules: planner perception_rules does not fit the "
                      "social-navigation world"});
  ExpectOneLineError(
      Run({"socialnav", "simulate", "--planner", "socialnav-rules", "--out", "x.db"}), kUsageError,
      {"nothing to simulate"});
  std::ofstream(Path("bad_traj_ped_filtered.csv"))
      << "id,frame,label,x_est,y_est,vx_est,vy_est\n1,1,ped,0,0,0,0\n1,2,ped,0,zero,0,0\n";
  ExpectOneLineError(with({"--planner", "socialnav-rules", "--tracks",
                           Path("bad_traj_ped_filtered.csv").string()}),
                     kInvalidInput, {"bad_traj_ped_filtered.csv:3"});
  // A deployment already stored is refused unless replaced.
  ExpectOneLineError(
      Run({"socialnav", "simulate", "--planner", "socialnav-rules", "--out", Shared("sn.db"),
           "--cases"}),
      kInvalidInput,
      {"already holds deployment \"case-nominal\" (and 2 more of this run)", "--replace"});
  // Stores: missing, not a store (a driving store is refused the same way:
  // socialnav/study's store test).
  ExpectOneLineError(Run({"socialnav", "score", "missing.db"}), kIoError,
                     {"missing.db: no such store file"});
  WriteFile(Path("garbage.db"), std::string(200, 'x'));
  ExpectOneLineError(Run({"socialnav", "score", "garbage.db"}), kInvalidInput,
                     {"garbage.db: not a hindsight socialnav store"});
  ExpectOneLineError(Run({"socialnav", "score", Shared("sn.db"), "--bandwidth", "wide"}),
                     kUsageError, {"--bandwidth wide: must be scott or a fixed bandwidth"});
}

TEST_F(SocialNavCliTest, ScoringVariantsRunOnTheSameStore) {
  // The fixed-bandwidth, grid and log-density variants run on the same store
  // (a planner of other dimensions is refused: the errors test).
  const RunResult r = RunOk({"socialnav", "score", Shared("sn.db"), "--candidates", "grid",
                             "--likelihood", "logpdf", "--bandwidth", "0.05", "--out", "v.json"});
  const nlohmann::json j = nlohmann::json::parse(ReadFile(Path("v.json")));
  EXPECT_EQ(j["format"], "hindsight.scores/1");
  EXPECT_THAT(j["params"]["source"].get<std::string>(),
              HasSubstr("candidates=grid delta=0.1 bandwidth=0.05/0.05 likelihood=logpdf"));
  EXPECT_EQ(j["scenes"].size(), 7u);
  EXPECT_THAT(r.err, HasSubstr("socialnav score: 7 deployments with planner socialnav-rules"));
}

}  // namespace
}  // namespace hindsight
