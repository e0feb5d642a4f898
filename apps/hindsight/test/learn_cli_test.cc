// End-to-end tests of `hindsight train-predictor`, `eval-predictor`,
// `finetune` and `simulate --predictor learned:...`: the real binary on a tiny
// simulated store, in a fresh temporary directory (cli_harness.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using ::testing::HasSubstr;

// A model small enough to train in a test.
const std::vector<std::string> kTiny = {"--d-model", "16", "--hidden", "32",
                                        "--layers",  "1",  "--modes",  "3"};

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class LearnCliTest : public CliFixture {
 protected:
  // Four 4 s source scenes, made once for the suite.
  static void SetUpTestSuite() {
    data_dir_ = fs::temp_directory_path() / ("hindsight_learn_cli-" + std::to_string(getpid()));
    fs::create_directories(data_dir_);
    const RunResult r =
        RunIn(data_dir_, {"simulate", "--behavior", "source", "--predictor", "cv", "--scenes", "4",
                          "--duration", "4", "--quiet", "--out", "src.db"});
    ASSERT_EQ(r.exit_code, kOk) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(data_dir_); }
  static std::string Source() { return (data_dir_ / "src.db").string(); }
  static fs::path data_dir_;
};
fs::path LearnCliTest::data_dir_;

TEST_F(LearnCliTest, TrainResumeEvaluateFineTuneAndDriveWithIt) {
  RunResult r = RunOk(With({"train-predictor", "--data", Source(), "--epochs", "2",
                            "--val-fraction", "0.3", "--out", "base.pt"},
                           kTiny));
  EXPECT_THAT(r.out, HasSubstr("epoch 1/2"));
  EXPECT_THAT(r.out, HasSubstr("epoch 2/2"));
  EXPECT_THAT(r.out, HasSubstr("parameters -> base.pt"));
  ASSERT_TRUE(fs::exists(Path("base.pt")));
  for (const auto& e : fs::directory_iterator(dir_))  // atomic writes leave no temp file
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp"))) << e.path();

  r = RunOk(With({"train-predictor", "--data", Source(), "--epochs", "3", "--val-fraction", "0.3",
                  "--resume", "--out", "base.pt"},
                 kTiny));
  EXPECT_THAT(r.out, HasSubstr("resumed after epoch 2 of 3"));
  EXPECT_THAT(r.out, HasSubstr("epoch 3/3"));
  EXPECT_THAT(r.out, Not(HasSubstr("epoch 1/3")));

  r = RunOk({"eval-predictor", "cv", "base.pt", "learned:base.pt", "--data", Source()});
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  EXPECT_EQ(Words(lines[1])[0], "predictor");
  EXPECT_EQ(Words(lines[2])[0], "cv");
  EXPECT_EQ(Words(lines[2])[1], "1");  // K
  EXPECT_EQ(Words(lines[3])[1], "3");
  // The bare path means learned:path: the same numbers (columns K .. minFDE_m).
  const auto bare = Words(lines[3]), spec = Words(lines[4]);
  ASSERT_EQ(bare.size(), 8u);
  ASSERT_EQ(spec.size(), 8u);
  for (int c = 1; c < 7; ++c) EXPECT_EQ(bare[c], spec[c]) << c;

  r = RunOk({"finetune", "--model", "base.pt", "--data", Source(), "--scenes",
             "stopped_truck-0000,intersection-0001", "--epochs", "1", "--out", "ft.pt"});
  EXPECT_THAT(r.out, HasSubstr("parameters train"));
  EXPECT_THAT(r.out, HasSubstr("decoder-last-half"));
  EXPECT_THAT(r.out, HasSubstr("epoch 1/1"));
  ASSERT_TRUE(fs::exists(Path("ft.pt")));

  r = RunOk({"simulate", "--predictor", "learned:ft.pt", "--scenes", "2", "--duration", "2",
             "--quiet", "--out", "deploy.db"});
  r = RunOk({"score", "deploy.db", "--quiet", "--out", "scores.csv"});
  EXPECT_THAT(ReadFile(Path("scores.csv")), HasSubstr("stopped_truck-0000"));
}

TEST_F(LearnCliTest, EvalPredictorWritesItsTableAsCsvAndJson) {
  const RunResult r = RunOk(
      {"eval-predictor", "cv", "idm", "--data", Source(), "--split", "train", "--out", "t.csv"});
  const auto printed = Lines(r.out);
  ASSERT_EQ(printed.size(), 4u) << r.out;
  const auto csv = Lines(ReadFile(Path("t.csv")));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[0], "# hindsight.openloop/1 split=train data=" + Source());
  EXPECT_EQ(csv[1], "predictor,K,humans,ADE_m,FDE_m,minADE_m,minFDE_m,ms_per_sample");
  for (int i = 0; i < 2; ++i) {
    const auto fields = Split(csv[2 + i], ',');
    const auto words = Words(printed[2 + i]);
    ASSERT_EQ(fields.size(), 8u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(fields[c], words[c]);  // predictor, K, humans
    for (int c = 3; c < 7; ++c)  // the printed table rounds to 3 decimals
      EXPECT_NEAR(std::stod(fields[c]), std::stod(words[c]), 6e-4) << c;
  }
  RunOk({"eval-predictor", "cv", "--data", Source(), "--out", "t.json"});
  const nlohmann::json doc = nlohmann::json::parse(ReadFile(Path("t.json")));
  EXPECT_EQ(doc.at("format"), "hindsight.openloop/1");
  EXPECT_EQ(doc.at("data"), Source());
  EXPECT_EQ(doc.at("split"), "all");
  ASSERT_EQ(doc.at("rows").size(), 1u);
  const nlohmann::json& row = doc.at("rows").at(0);
  EXPECT_EQ(row.at("predictor"), "cv");
  EXPECT_EQ(row.at("K"), 1);
  EXPECT_GT(row.at("humans").get<int>(), 0);
  for (const char* key : {"ADE_m", "FDE_m", "minADE_m", "minFDE_m", "ms_per_sample"})
    EXPECT_TRUE(row.at(key).is_number()) << key;
  EXPECT_EQ(row.at("ADE_m"), row.at("minADE_m"));     // one mode: min over K is the mode
  for (const auto& e : fs::directory_iterator(dir_))  // atomic writes leave no temp file
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp"))) << e.path();
  ExpectOneLineError(Run({"eval-predictor", "cv", "--data", Source(), "--out", "t.txt"}),
                     kUsageError, {"--out", ".csv"});
  EXPECT_FALSE(fs::exists(Path("t.txt")));
}

TEST_F(LearnCliTest, BadArgumentsAndModelFilesGiveOneLineErrors) {
  ExpectOneLineError(Run({"train-predictor", "--data", Source(), "--out", "base.txt"}), kUsageError,
                     {"--out", ".pt"});
  ExpectOneLineError(Run({"train-predictor", "--data", Source(), "--loss", "div", "--out", "b.pt"}),
                     kUsageError, {"must include pred"});
  ExpectOneLineError(Run({"eval-predictor", "learned:missing.pt", "--data", Source()}), kIoError,
                     {"missing.pt", "no such model file"});
  WriteFile(Path("junk.pt"), "not a model");
  // A model file that is not a model is a bad option value (exit 2), as an unknown spec is.
  ExpectOneLineError(Run({"eval-predictor", "learned:junk.pt", "--data", Source()}), kUsageError,
                     {"not a hindsight predictor checkpoint"});
  ExpectOneLineError(Run({"eval-predictor", "torchscript:junk.pt", "--data", Source()}),
                     kUsageError, {"not a TorchScript module"});
  ExpectOneLineError(Run({"eval-predictor", "lstm:x.pt", "--data", Source()}), kUsageError,
                     {"unknown predictor"});
  ExpectOneLineError(Run({"simulate", "--predictor", "learned:junk.pt", "--out", "d.db"}),
                     kUsageError, {"not a hindsight predictor checkpoint"});
  RunOk(With({"train-predictor", "--data", Source(), "--epochs", "1", "--out", "base.pt"}, kTiny));
  ExpectOneLineError(Run({"finetune", "--model", "base.pt", "--data", Source(), "--scenes",
                          "stopped_truck-0000", "--unfreeze", "wings", "--out", "ft.pt"}),
                     kUsageError, {"\"wings\""});
  ExpectOneLineError(Run({"finetune", "--model", "junk.pt", "--data", Source(), "--scenes",
                          "stopped_truck-0000", "--out", "ft.pt"}),
                     kUsageError, {"junk.pt", "not a hindsight predictor checkpoint"});
  ExpectOneLineError(Run({"finetune", "--model", "base.pt", "--data", Source(), "--scenes",
                          "no-such-scene", "--out", "ft.pt"}),
                     kInvalidInput, {"no-such-scene"});
  ExpectOneLineError(Run({"eval-predictor", "cv", "--data", Source(), "--split", "half"}),
                     kUsageError, {"--split"});
}

}  // namespace
}  // namespace hindsight
