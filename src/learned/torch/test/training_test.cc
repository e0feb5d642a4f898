#include "learned/predictor/training.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include "core/error.h"
#include "learned/predictor/test/test_data.h"
#include "learned/torch/net.h"
#include "storage/atomic_file.h"

namespace hindsight::learned {
namespace {

using testing::TempPath;

TrainOptions Tiny(int epochs) {
  TrainOptions o;
  o.model = testing::TinyConfig();
  o.epochs = epochs;
  o.batch_size = 8;
  o.lr = 3e-3;
  o.threads = 1;
  return o;
}

const Dataset& Train() {
  static const Dataset d = testing::SimulatedDataset(3);
  return d;
}
const Dataset& Val() {
  static const Dataset d = testing::SimulatedDataset(1, 3);
  return d;
}

void ExpectSameWeights(const std::string& a, const std::string& b) {
  Checkpoint x = LoadCheckpoint(a), y = LoadCheckpoint(b);
  auto pa = x.net->named_parameters(), pb = y.net->named_parameters();
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
}

TEST(TrainPredictorTest, LossFallsAndValidationIsReported) {
  const std::string out = TempPath("train");
  std::vector<EpochReport> seen;
  const TrainReport r = TrainPredictor(Train(), Val(), Tiny(6), out,
                                       [&](const EpochReport& e) { seen.push_back(e); });
  ASSERT_EQ(r.epochs.size(), 6u);
  ASSERT_EQ(seen.size(), 6u);
  EXPECT_LT(r.epochs.back().pred, r.epochs.front().pred);
  EXPECT_TRUE(std::isfinite(r.epochs.back().val_ade_m));
  EXPECT_LE(r.epochs.back().val_min_ade_m, r.epochs.back().val_ade_m + 1e-9);
  EXPECT_EQ(r.parameters, r.trainable);
  EXPECT_EQ(LoadCheckpoint(out).epochs_done, 6);
  std::filesystem::remove(out);
}

TEST(TrainPredictorTest, SeededRunsAreIdenticalAndResumeContinuesExactly) {
  const std::string a = TempPath("a"), b = TempPath("b");
  TrainPredictor(Train(), Val(), Tiny(2), a);
  // Stop after one epoch, then resume to two.
  TrainPredictor(Train(), Val(), Tiny(1), b);
  TrainOptions resume = Tiny(2);
  resume.resume = true;
  const TrainReport r = TrainPredictor(Train(), Val(), resume, b);
  EXPECT_EQ(r.resumed_from, 1);
  ASSERT_EQ(r.epochs.size(), 1u);
  EXPECT_EQ(r.epochs[0].epoch, 2);
  ExpectSameWeights(a, b);
  // The file too, byte for byte: no wall time in it, the optimiser state by
  // parameter position (LibTorch's own keys it by memory address).
  EXPECT_TRUE(ReadWholeFile(a) == ReadWholeFile(b));
  // A different config cannot resume that file.
  resume.model.d_model = 32;
  EXPECT_THROW(TrainPredictor(Train(), Val(), resume, b), InvalidInput);
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(FineTuneTest, FrozenWeightsStayBitIdentical) {
  const std::string base = TempPath("base"), ft = TempPath("ft");
  TrainPredictor(Train(), Val(), Tiny(1), base);
  FineTuneOptions o;
  o.epochs = 2;
  o.lr = 1e-3;
  o.batch_size = 8;
  o.threads = 1;
  const TrainReport r = FineTune(base, Val(), Dataset{}, o, ft);
  ASSERT_EQ(r.epochs.size(), 2u);
  EXPECT_TRUE(std::isnan(r.epochs[0].val_ade_m));  // no validation data given
  std::int64_t last_half = 0;
  for (const ParameterGroup& g : ParameterGroups(testing::TinyConfig()))
    if (g.name == "decoder-last-half") last_half = g.parameters;
  EXPECT_EQ(r.trainable, last_half);
  EXPECT_LT(r.trainable, r.parameters);
  Checkpoint before = LoadCheckpoint(base), after = LoadCheckpoint(ft);
  auto pb = before.net->named_parameters(), pa = after.net->named_parameters();
  int changed = 0, frozen = 0;
  for (const auto& p : pb) {
    const bool trains = p.key().rfind("decoder.4.", 0) == 0 || p.key().rfind("decoder.6.", 0) == 0;
    if (trains) {
      changed += !torch::equal(p.value(), pa[p.key()]);
    } else {
      EXPECT_TRUE(torch::equal(p.value(), pa[p.key()])) << p.key() << " should be frozen";
      ++frozen;
    }
  }
  EXPECT_EQ(changed, 4);  // two weights, two biases
  EXPECT_GT(frozen, 10);
  const auto [total, trainable] = CountParameters(ft, "decoder-last-half");
  EXPECT_EQ(total, r.parameters);
  EXPECT_EQ(trainable, r.trainable);
  std::filesystem::remove(base);
  std::filesystem::remove(ft);
}

TEST(FineTuneTest, AnInterruptedRunResumesToTheSameBytes) {
  const std::string base = TempPath("base3"), whole = TempPath("whole"), part = TempPath("part");
  TrainPredictor(Train(), Dataset{}, Tiny(1), base);
  FineTuneOptions o;
  o.epochs = 3;
  o.lr = 1e-3;
  o.batch_size = 8;
  o.threads = 1;
  o.resume = true;
  FineTune(base, Val(), Dataset{}, o, whole);
  EXPECT_FALSE(LoadCheckpoint(whole).has_optimizer);  // the finished model: weights only
  // Stopped after epoch 1 (the callback runs once its checkpoint is written).
  EXPECT_THROW(FineTune(base, Val(), Dataset{}, o, part,
                        [](const EpochReport& e) {
                          if (e.epoch == 1) throw std::runtime_error("stopped");
                        }),
               std::runtime_error);
  EXPECT_TRUE(LoadCheckpoint(part).has_optimizer);  // unfinished: resumable
  const TrainReport r = FineTune(base, Val(), Dataset{}, o, part);
  EXPECT_EQ(r.resumed_from, 1);
  ASSERT_EQ(r.epochs.size(), 2u);
  EXPECT_EQ(r.epochs[0].epoch, 2);
  EXPECT_TRUE(ReadWholeFile(part) == ReadWholeFile(whole));
  // A finished one is left as it is; another fine-tuning is refused.
  EXPECT_TRUE(FineTune(base, Val(), Dataset{}, o, part).epochs.empty());
  EXPECT_TRUE(ReadWholeFile(part) == ReadWholeFile(whole));
  o.lr = 2e-3;
  EXPECT_THROW(FineTune(base, Val(), Dataset{}, o, part), InvalidInput);
  std::filesystem::remove(base);
  std::filesystem::remove(whole);
  std::filesystem::remove(part);
}

TEST(FineTuneTest, BadGroupsAndLossesAreRejected) {
  const std::string base = TempPath("base2");
  TrainPredictor(Train(), Dataset{}, Tiny(1), base);
  FineTuneOptions o;
  o.epochs = 1;
  o.unfreeze = "decoder-last-half,wings";
  try {
    FineTune(base, Val(), Dataset{}, o, TempPath("never"));
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("\"wings\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(FineTune("/nonexistent.pt", Val(), Dataset{}, FineTuneOptions{}, TempPath("n")),
               IoError);
  std::filesystem::remove(base);
}

TEST(LossWeightsTest, ParseListsTheTerms) {
  const LossWeights d;
  LossWeights w = LossWeights::Parse("pred");
  EXPECT_EQ(w.pred, d.pred);
  EXPECT_EQ(w.ec, 0.0);
  EXPECT_EQ(w.div, 0.0);
  w = LossWeights::Parse("pred,div,ec");
  EXPECT_EQ(w.ec, d.ec);
  EXPECT_EQ(w.div, d.div);
  EXPECT_THROW(LossWeights::Parse("div"), InvalidInput);
  EXPECT_THROW(LossWeights::Parse("pred,kl"), InvalidInput);
  EXPECT_THROW(LossWeights::Parse("pred,pred"), InvalidInput);
  EXPECT_THROW(TrainPredictor(Dataset{}, Dataset{}, Tiny(1), TempPath("e")), InvalidInput);
}

}  // namespace
}  // namespace hindsight::learned
