// The CVAE perception planner: goal reaching per sensor bit (issue 5's
// acceptance), the data's per-step spread, replay, contexts, options and
// checkpoint files. One small model is trained once for the whole binary.
#include <ATen/Context.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/test/error_of.h"
#include "learned/planners/evaluation.h"
#include "learned/planners/test/trained_models.h"
#include "learned/torch/cvae_sampler.h"
#include "storage/atomic_file.h"

namespace hindsight::learned::planners {
namespace {

using ::hindsight::testing::ErrorOf;
using perception::PerceptionRuleSampler;
using perception::PerceptionWorld;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::SmallCvae;
using testing::TempPath;

// Standard deviation over samples of the heading at each step, rad.
std::vector<double> StdDevPerStep(const JointActionSamples& x) {
  std::vector<double> out(x.horizon);
  for (int t = 0; t < x.horizon; ++t) {
    double sum = 0.0, sum2 = 0.0;
    for (int s = 0; s < x.num_samples; ++s) sum += x.at(s, t, 0);
    const double mean = sum / x.num_samples;
    for (int s = 0; s < x.num_samples; ++s) sum2 += std::pow(x.at(s, t, 0) - mean, 2);
    out[t] = std::sqrt(sum2 / (x.num_samples - 1));
  }
  return out;
}

TEST(CvaeOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_EQ(CvaeConfig{}.Validate(), "");
  EXPECT_EQ(CvaeTrainOptions{}.Validate(), "");
  CvaeTrainOptions o;
  o.model.latent_dim = 0;
  EXPECT_EQ(o.Validate(), "model.latent_dim = 0: must be in [1, 64]");
  o = {};
  o.kl_weight = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("kl_weight = -1"));
  o = {};
  o.loop.batch_size = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("loop.batch_size = 0"));
}

TEST(CvaeConfigTest, JsonRoundTripAndErrors) {
  CvaeConfig c;
  c.latent_dim = 3;
  EXPECT_EQ(CvaeConfig::FromJson(c.ToJson()).ToJson(), c.ToJson());
  EXPECT_THAT(ErrorOf([] { CvaeConfig::FromJson("{}"); }),
              HasSubstr("CvaeConfig: \"horizon\" missing or not an integer"));
}

TEST(CvaeSamplerTest, SamplesUnderEachBitReachThatBitsGoal) {
  const CvaeSampler sampler(SmallCvae().path);
  const PerceptionWorld world;
  const GoalReachRates r = MeasureGoalReaching(sampler, world, 500, 3);
  EXPECT_GE(r.correct_goal[0], 0.95) << "bit 0 -> g_1";
  EXPECT_GE(r.correct_goal[1], 0.95) << "bit 1 -> g_2";
  EXPECT_EQ(world.ReachedGoal(sampler.MeanPath(false).values), perception::kClearGoal);
  EXPECT_EQ(world.ReachedGoal(sampler.MeanPath(true).values), perception::kObstacleGoal);
}

TEST(CvaeSamplerTest, ReproducesTheDemonstrationsSpreadPerStep) {
  const CvaeSampler sampler(SmallCvae().path);
  const PerceptionRuleSampler rules;
  for (bool bit : {false, true}) {
    Rng a(1), b(2);
    const auto model =
        StdDevPerStep(sampler.Sample(PerceptionRuleSampler::ToSamplerContext(bit), 2000, a));
    const auto data =
        StdDevPerStep(rules.Sample(PerceptionRuleSampler::ToSamplerContext(bit), 2000, b));
    for (int t = 0; t < 8; ++t) {
      if (data[t] < 1e-6) {  // a saturated turn: no spread in the data
        EXPECT_LT(model[t], 0.02) << "bit " << bit << " step " << t;
        continue;
      }
      EXPECT_NEAR(model[t], data[t], 0.35 * data[t]) << "bit " << bit << " step " << t;
    }
  }
}

TEST(CvaeSamplerTest, HasThePerceptionSamplersShape) {
  const CvaeSampler sampler(SmallCvae().path);
  EXPECT_EQ(sampler.name(), "cvae");
  EXPECT_EQ(sampler.horizon(), 8);
  ASSERT_EQ(sampler.robot_dims().size(), 1u);
  EXPECT_EQ(sampler.robot_dims()[0].name, "robot_heading_rad");
  EXPECT_TRUE(sampler.robot_dims()[0].is_angle);
  EXPECT_TRUE(sampler.human_dims().empty());
  EXPECT_EQ(sampler.checkpoint().epochs_done, 40);
  EXPECT_THAT(sampler.checkpoint().meta_json, HasSubstr("\"trainer\":\"TrainCvae\""));
}

TEST(CvaeSamplerTest, SameSeedReplaysBitForBitAndOtherSeedsDiffer) {
  const CvaeSampler sampler(SmallCvae().path);
  const SamplerContext c = PerceptionRuleSampler::ToSamplerContext(true);
  Rng r1(5), r2(5), r3(6);
  const auto x = sampler.Sample(c, 50, r1);
  EXPECT_EQ(x.values, sampler.Sample(c, 50, r2).values);
  EXPECT_NE(x.values, sampler.Sample(c, 50, r3).values);
}

TEST(CvaeSamplerTest, RejectsBadContextsNamingItself) {
  const CvaeSampler sampler(SmallCvae().path);
  Rng rng(1);
  SamplerContext none;
  none.Set("behaviour_cue", 0.5);
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(none, 3, rng); }), HasSubstr("cvae: "));
  SamplerContext half;
  half.Set("sensor_bit", 0.5);
  const std::string e = ErrorOf([&] { sampler.Sample(half, 3, rng); });
  EXPECT_THAT(e, HasSubstr("cvae: context sensor_bit = 0.5: must be exactly 0 or 1"));
  EXPECT_THAT(e, Not(HasSubstr("perception_rules")));
}

TEST(CvaeTrainingTest, RejectsBadInputsAndUnwritablePaths) {
  const PerceptionWorld world;
  const auto demos = world.Generate(20, 0);
  EXPECT_THAT(ErrorOf([&] { TrainCvae({}, world, CvaeTrainOptions{}, TempPath("c.pt")); }),
              HasSubstr("no demos"));
  CvaeTrainOptions o;
  o.loop.lr = 0;
  EXPECT_THAT(ErrorOf([&] { TrainCvae(demos, world, o, TempPath("c.pt")); }),
              HasSubstr("CvaeTrainOptions.loop.lr = 0"));
  auto short_demos = demos;
  short_demos[2].headings_rad.resize(3);
  EXPECT_THAT(ErrorOf([&] { TrainCvae(short_demos, world, CvaeTrainOptions{}, TempPath("c.pt")); }),
              HasSubstr("demos[2] has 3 heading actions"));
  EXPECT_THROW(TrainCvae(demos, world, CvaeTrainOptions{}, "/nonexistent-dir/c.pt"), IoError);
}

TEST(CvaeTrainingTest, SameSeedWritesTheSameFileWhateverTorchsProcessWideSeed) {
  const PerceptionWorld world;
  const auto demos = world.Generate(200, 3);
  CvaeTrainOptions o;
  o.model.hidden = 16;
  o.loop.epochs = 2;
  const std::string a = TempPath("cvae_same_a.pt"), b = TempPath("cvae_same_b.pt");
  at::manual_seed(1);
  TrainCvae(demos, world, o, a);
  at::manual_seed(2);  // the training's noise and weights come from its own generator
  TrainCvae(demos, world, o, b);
  EXPECT_EQ(ReadWholeFile(a), ReadWholeFile(b));
  o.loop.seed = 1;
  TrainCvae(demos, world, o, b);
  EXPECT_NE(ReadWholeFile(a), ReadWholeFile(b));
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(CvaeCheckpointTest, BadFilesGiveClearErrors) {
  EXPECT_THROW(CvaeSampler{"/nonexistent-dir/cvae.pt"}, IoError);
  const std::string junk = TempPath("junk_cvae.pt");
  std::ofstream(junk) << "junk";
  EXPECT_THAT(ErrorOf([&] { CvaeSampler{junk}; }),
              HasSubstr(junk + ": not a hindsight.cvae/1 checkpoint"));
  EXPECT_THAT(ErrorOf([&] { CvaeSampler{testing::SmallVqVae().path}; }),
              HasSubstr("format \"hindsight.vqvae/1\": expected \"hindsight.cvae/1\""));
  testing::RemoveFile(junk);
}

}  // namespace
}  // namespace hindsight::learned::planners
