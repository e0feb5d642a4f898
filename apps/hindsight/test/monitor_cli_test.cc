// End-to-end tests of `hindsight monitor train|eval` and `report --monitor`:
// the real binary on simulated stores (docs/monitor.md).
#include <nlohmann/json.hpp>

#include "cli_harness.h"

namespace hindsight::cli_harness {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

class MonitorCliTest : public CliFixture {
 protected:
  // A training store (suite seed 1) and a held-out one (seed 2): short scenes.
  void Simulate() {
    RunOk({"simulate", "--scenes", "12", "--duration", "6", "--seed", "1", "--threads", "2",
           "--quiet", "--out", "train.db"});
    RunOk({"simulate", "--scenes", "6", "--duration", "6", "--seed", "2", "--threads", "2",
           "--quiet", "--out", "test.db"});
  }
};

TEST_F(MonitorCliTest, TrainEvalAndReport) {
  Simulate();
  const RunResult train =
      RunOk({"monitor", "train", "train.db", "--out", "model.json", "--grm-threshold", "0.05"});
  EXPECT_THAT(train.out, HasSubstr("pred_grm"));  // the importances table
  EXPECT_THAT(train.err, HasSubstr("monitor train: 12 scenes"));
  const Json model = Json::parse(ReadFile(Path("model.json")));
  EXPECT_EQ(model["format"], "hindsight.monitor/1");
  EXPECT_EQ(model["features"].size(), model["weights"].size());
  EXPECT_EQ(model["grm_threshold"], 0.05);
  EXPECT_TRUE(model["alarm_thresholds"].contains("monitor"));

  const RunResult eval = RunOk({"monitor", "eval", "test.db", "--model", "model.json", "--out",
                                "eval.json", "--bootstrap", "20"});
  for (const char* score : {"monitor", "trfd_q", "runtime_ade_m", "hindsight_ade_m"})
    EXPECT_THAT(eval.out, HasSubstr(score));
  EXPECT_THAT(eval.err, HasSubstr("monitor eval: 6 scenes"));
  const Json e = Json::parse(ReadFile(Path("eval.json")));
  EXPECT_EQ(e["format"], "hindsight.monitor-eval/1");
  ASSERT_EQ(e["scores"].size(), 4u);
  EXPECT_EQ(e["scores"][0]["name"], "monitor");
  // Deterministic: the same evaluation twice.
  RunOk({"monitor", "eval", "test.db", "--model", "model.json", "--out", "eval2.json",
         "--bootstrap", "20"});
  EXPECT_EQ(ReadFile(Path("eval.json")), ReadFile(Path("eval2.json")));

  RunOk({"score", "test.db", "--out", "scores.csv", "--quiet"});
  RunOk({"report", "test.db", "--scores", "scores.csv", "--no-renders", "--monitor", "eval.json",
         "--out", "report.html"});
  const std::string html = ReadFile(Path("report.html"));
  EXPECT_THAT(html, HasSubstr("id=\"monitor-1\""));
  EXPECT_THAT(html, HasSubstr("id=\"monitor-table-1\""));
  EXPECT_THAT(html, HasSubstr("fig-monitor-auroc-1"));
}

TEST_F(MonitorCliTest, ErrorLines) {
  RunOk({"simulate", "--scenes", "3", "--duration", "4", "--threads", "2", "--quiet", "--out",
         "train.db"});
  // A store whose replans have no predictions (exported, stripped, imported).
  RunOk({"export", "train.db", "--out", "all.jsonl"});
  std::string stripped;
  for (const std::string& line : Lines(ReadFile(Path("all.jsonl")))) {
    Json d = Json::parse(line);
    for (Json& r : d["replans"]) r.erase("predictions"), r.erase("predicted_rewards");
    stripped += d.dump() + "\n";
  }
  WriteFile(Path("bare.jsonl"), stripped);
  RunOk({"import", "bare.jsonl", "--store", "bare.db"});
  ExpectOneLineError(Run({"monitor", "train", "bare.db", "--out", "m.json"}), kInvalidInput,
                     {"bare.db", "has predictions"});
  EXPECT_FALSE(fs::exists(Path("m.json")));
  ExpectOneLineError(
      Run({"monitor", "train", "train.db", "--out", "m.json", "--grm-threshold", "0.999"}),
      kInvalidInput,
      {"train.db", "labels are 0: both classes are needed", "--grm-threshold 0.999"});
  ExpectOneLineError(
      Run({"monitor", "train", "train.db", "--out", "m.json", "--features", "pred_grm,no_such"}),
      kUsageError, {"--features no_such: unknown feature", "pred_grm"});
  ExpectOneLineError(
      Run({"monitor", "train", "train.db", "--out", "m.json", "--grm-threshold", "1.5"}),
      kUsageError, {"--grm-threshold 1.5: must be in [0, 1)"});
  ExpectOneLineError(Run({"monitor", "train", "train.db", "--out", "m.csv"}), kUsageError,
                     {"--out"});
  ExpectOneLineError(Run({"monitor", "eval", "train.db", "--model", "missing.json"}), kIoError,
                     {"missing.json"});
  WriteFile(Path("bad.json"), "{\"format\": \"hindsight.monitor/1\", \"features\": [\"x\"]}");
  ExpectOneLineError(Run({"monitor", "eval", "train.db", "--model", "bad.json"}), kInvalidInput,
                     {"bad.json: features: unknown feature \"x\""});
  ExpectOneLineError(
      Run({"monitor", "eval", "train.db", "--model", "bad.json", "--bootstrap", "-1"}), kUsageError,
      {"--bootstrap -1"});
}

}  // namespace
}  // namespace hindsight::cli_harness
