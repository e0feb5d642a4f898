// The VQ-VAE planner: training (purity, determinism, errors), the
// acceptance criteria of issue 5 (outcome frequencies of the generator,
// conditionals at fixed contexts, the data's spread), sampling (replay,
// shape, contexts) and checkpoint files. One small model is trained once for
// the whole binary (trained_models.h).
#include <ATen/Context.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>

#include "core/error.h"
#include "core/test/error_of.h"
#include "learned/planners/evaluation.h"
#include "learned/planners/test/trained_models.h"
#include "learned/torch/vqvae_sampler.h"

namespace hindsight::learned::planners {
namespace {

using ::hindsight::testing::ErrorOf;
using socialnav::RuleBasedGenerator;
using socialnav::SocialNavRuleSampler;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::SmallVqVae;
using testing::TempPath;

SamplerContext Context(double cue, int goal) {
  return SocialNavRuleSampler::ToSamplerContext({cue, goal});
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(VqVaeOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_EQ(VqVaeConfig{}.Validate(), "");
  EXPECT_EQ(VqVaeTrainOptions{}.Validate(), "");
  VqVaeTrainOptions o;
  o.model.num_codes = 0;
  EXPECT_EQ(o.Validate(), "model.num_codes = 0: must be in [1, 64]");
  o = {};
  o.model.code_noise_stddev = -0.1;
  EXPECT_THAT(o.Validate(), HasSubstr("model.code_noise_stddev = -0.1"));
  o = {};
  o.loop.epochs = 0;
  EXPECT_EQ(o.Validate(), "loop.epochs = 0: must be in [1, 100000]");
  o = {};
  o.loop.final_lr_fraction = 0.0;
  EXPECT_THAT(o.Validate(), HasSubstr("loop.final_lr_fraction = 0"));
  o = {};
  o.prior_weight = 0.0;
  EXPECT_THAT(o.Validate(), HasSubstr("prior_weight = 0"));
  o = {};
  o.encoder_lr_scale = 2.0;
  EXPECT_THAT(o.Validate(), HasSubstr("encoder_lr_scale = 2"));
}

TEST(VqVaeOptionsTest, LearningRateDecaysByACosine) {
  TrainLoopOptions loop;
  loop.epochs = 5;
  loop.lr = 1e-2;
  loop.final_lr_fraction = 0.1;
  EXPECT_DOUBLE_EQ(loop.LearningRate(1), 1e-2);
  EXPECT_DOUBLE_EQ(loop.LearningRate(3), 1e-2 * (0.1 + 0.9 * 0.5));  // cos(pi/2) = 0
  EXPECT_NEAR(loop.LearningRate(5), 1e-3, 1e-15);
  loop.epochs = 1;
  EXPECT_DOUBLE_EQ(loop.LearningRate(1), 1e-2);
}

TEST(VqVaeConfigTest, JsonRoundTripAndErrors) {
  VqVaeConfig c;
  c.latent_dim = 3;
  c.code_noise_stddev = 0.25;
  EXPECT_EQ(VqVaeConfig::FromJson(c.ToJson()).ToJson(), c.ToJson());
  EXPECT_THAT(ErrorOf([] { VqVaeConfig::FromJson("[1]"); }), HasSubstr("must be a JSON object"));
  EXPECT_THAT(ErrorOf([] { VqVaeConfig::FromJson("{\"horizon\": 6}"); }),
              HasSubstr("\"robot_start_heading_rad\" missing or not a number"));
  EXPECT_THAT(ErrorOf([] { VqVaeConfig::FromJson("{nope"); }), HasSubstr("not JSON"));
  std::string bad = c.ToJson();
  bad.replace(bad.find("\"hidden\":128"), 12, "\"hidden\":1");
  EXPECT_THAT(ErrorOf([&] { VqVaeConfig::FromJson(bad); }), HasSubstr("hidden = 1"));
}

TEST(VqVaeTrainingTest, EveryCodeIsOneOutcomeAndEveryEpochIsReported) {
  const auto& m = SmallVqVae();
  const VqVaeTrainReport& r = m.report;
  EXPECT_EQ(r.num_demos, 4000);
  ASSERT_EQ(r.epochs.size(), 30u);
  EXPECT_EQ(r.epochs.front().epoch, 1);
  EXPECT_EQ(r.epochs.back().epochs, 30);
  for (const char* term : {"loss", "nll", "codebook", "commitment", "prior_ce"})
    EXPECT_FALSE(std::isnan(r.epochs.back().Loss(term))) << term;
  EXPECT_THAT(r.epochs.back().details, HasSubstr("purity"));
  // The NLL falls as the decoder learns each outcome's spread.
  EXPECT_LT(r.epochs.back().Loss("nll"), r.epochs.front().Loss("nll") - 5.0);
  // k-means gives one cluster per outcome; training keeps it so.
  EXPECT_GE(r.initial_codes.purity, 0.99);
  EXPECT_GE(r.codes.purity, 0.99);
  std::set<int> outcomes(r.codes.majority.begin(), r.codes.majority.end());
  EXPECT_EQ(outcomes.size(), 6u) << "each of the 6 codes holds its own outcome";
  EXPECT_GT(r.min_code_distance, 3 * m.options.model.code_noise_stddev);
  EXPECT_GT(r.parameters, 10000);
}

TEST(VqVaeTrainingTest, SameSeedWritesTheSameFileAndCheckpointsAreAtomic) {
  const auto demos = RuleBasedGenerator().Generate(200, 5);
  VqVaeTrainOptions o;
  o.model.hidden = 16;
  o.loop.epochs = 2;
  const std::string a = TempPath("same_a.pt"), b = TempPath("same_b.pt");
  std::vector<int> epochs_seen;
  TrainVqVae(demos, socialnav::SocialNavWorld(), o, a,
             [&](const EpochSummary& e) { epochs_seen.push_back(e.epoch); });
  // The training draws from its own generator: moving torch's process-wide
  // one in between changes nothing.
  at::manual_seed(12345);
  TrainVqVae(demos, socialnav::SocialNavWorld(), o, b);
  EXPECT_EQ(epochs_seen, (std::vector<int>{1, 2}));
  EXPECT_EQ(Slurp(a), Slurp(b));
  EXPECT_FALSE(std::filesystem::exists(a + ".tmp." + std::to_string(::getpid())));
  EXPECT_EQ(VqVaeSampler(a).checkpoint().epochs_done, 2);
  o.loop.seed = 1;
  TrainVqVae(demos, socialnav::SocialNavWorld(), o, b);
  EXPECT_NE(Slurp(a), Slurp(b));
  testing::RemoveFile(a);
  testing::RemoveFile(b);
}

TEST(VqVaeTrainingTest, RejectsBadInputsBeforeTraining) {
  const auto demos = RuleBasedGenerator().Generate(10, 0);
  const socialnav::SocialNavWorld world;
  VqVaeTrainOptions o;
  o.loop.epochs = 0;
  EXPECT_THAT(ErrorOf([&] { TrainVqVae(demos, world, o, TempPath("x.pt")); }),
              HasSubstr("VqVaeTrainOptions.loop.epochs = 0"));
  EXPECT_THAT(ErrorOf([&] {
                TrainVqVae(std::span(demos).first(5), world, VqVaeTrainOptions{}, TempPath("x.pt"));
              }),
              HasSubstr("5 demos: needs at least num_codes = 6"));
  auto short_demos = demos;
  short_demos[3].human_headings_rad.pop_back();
  EXPECT_THAT(
      ErrorOf([&] { TrainVqVae(short_demos, world, VqVaeTrainOptions{}, TempPath("x.pt")); }),
      HasSubstr("demos[3] has 6 robot and 5 human heading actions"));
  EXPECT_THROW(TrainVqVae(demos, world, VqVaeTrainOptions{}, "/nonexistent-dir/vqvae.pt"), IoError);
}

TEST(VqVaeSamplerTest, ReproducesTheGeneratorsOutcomeFrequencies) {
  const VqVaeSampler sampler(SmallVqVae().path);
  const RuleBasedGenerator generator;
  const OutcomeFrequencyComparison c = CompareOutcomeFrequencies(sampler, generator, 1000, 20, 7);
  for (int o = 0; o < socialnav::kNumOutcomes; ++o)
    EXPECT_NEAR(c.model[o], c.expected[o], 0.03) << socialnav::OutcomeName(o);
}

TEST(VqVaeSamplerTest, ConditionalOutcomeFrequenciesFollowTheContext) {
  // The small test model is looser than the full one (docs/genplan.md: within
  // 0.03 of the exact conditionals at full size).
  const VqVaeSampler sampler(SmallVqVae().path);
  const RuleBasedGenerator generator;
  for (const socialnav::SocialNavContext context :
       {socialnav::SocialNavContext{0.5, 0}, socialnav::SocialNavContext{0.9, 0},
        socialnav::SocialNavContext{0.1, 1}}) {
    const OutcomeFrequencyComparison c =
        CompareOutcomeFrequenciesAt(sampler, generator, context, 4000, 8);
    for (int o = 0; o < socialnav::kNumOutcomes; ++o)
      EXPECT_NEAR(c.model[o], c.expected[o], 0.07)
          << socialnav::OutcomeName(o) << " at delta " << context.behaviour_cue;
  }
}

TEST(VqVaeSamplerTest, ReproducesTheDatasSpreadWithinAnOutcome) {
  const auto& m = SmallVqVae();
  const VqVaeSampler sampler(m.path);
  const SpreadComparison s = CompareWithinOutcomeSpread(sampler, socialnav::SocialNavWorld(),
                                                        std::span(m.demos).first(500), 10, 9);
  for (std::size_t t = 0; t < s.data_human_rad.size(); ++t) {
    EXPECT_NEAR(s.model_human_rad[t], s.data_human_rad[t], 0.35 * s.data_human_rad[t]) << t;
    if (t > 0) {
      EXPECT_NEAR(s.model_robot_rad[t], s.data_robot_rad[t], 0.35 * s.data_robot_rad[t]) << t;
    }
  }
  EXPECT_LT(s.model_robot_rad[0], 0.02);  // the saturated first turn stays sharp
}

TEST(VqVaeSamplerTest, HasTheRuleSamplersShapeAndWrappedHeadings) {
  const VqVaeSampler sampler(SmallVqVae().path);
  const SocialNavRuleSampler rules;
  EXPECT_EQ(sampler.name(), "vqvae");
  EXPECT_EQ(sampler.horizon(), 6);
  ASSERT_EQ(sampler.robot_dims().size(), 1u);
  ASSERT_EQ(sampler.human_dims().size(), 1u);
  EXPECT_EQ(sampler.robot_dims()[0].name, rules.robot_dims()[0].name);
  EXPECT_EQ(sampler.human_dims()[0].name, rules.human_dims()[0].name);
  EXPECT_TRUE(sampler.robot_dims()[0].is_angle);
  EXPECT_TRUE(sampler.human_dims()[0].is_angle);
  Rng rng(3);
  const JointActionSamples x = sampler.Sample(Context(0.5, 0), 250, rng);
  EXPECT_EQ(x.Validate(), "");
  bool near_pi = false;
  for (int s = 0; s < x.num_samples; ++s)
    for (int t = 0; t < x.horizon; ++t) {
      EXPECT_GT(x.at(s, t, 1), -std::numbers::pi);
      EXPECT_LE(x.at(s, t, 1), std::numbers::pi);
      near_pi |= std::abs(x.at(s, t, 1)) > 2.5;  // the pedestrian walks towards -x
    }
  EXPECT_TRUE(near_pi);
}

TEST(VqVaeSamplerTest, SameSeedReplaysBitForBitAndOtherSeedsDiffer) {
  const VqVaeSampler a(SmallVqVae().path), b(SmallVqVae().path);
  Rng r1(42), r2(42), r3(43);
  const auto x = a.Sample(Context(0.4, 1), 100, r1);
  const auto y = b.Sample(Context(0.4, 1), 100, r2);
  const auto z = a.Sample(Context(0.4, 1), 100, r3);
  EXPECT_EQ(x.values, y.values);
  EXPECT_NE(x.values, z.values);
  // A second call continues the stream: new samples.
  EXPECT_NE(a.Sample(Context(0.4, 1), 100, r1).values, x.values);
}

TEST(VqVaeSamplerTest, ModeTableHasOneOutcomePerCodeAndThePriorsOdds) {
  const VqVaeSampler sampler(SmallVqVae().path);
  const socialnav::SocialNavWorld world;
  const std::vector<VqVaeMode> modes = sampler.Modes(Context(0.5, 0));
  ASSERT_EQ(modes.size(), 6u);
  const std::vector<double> p = sampler.CodeProbabilities(Context(0.5, 0));
  double total = 0.0;
  std::set<int> outcomes;
  for (const VqVaeMode& m : modes) {
    EXPECT_EQ(m.probability, p[m.code]);
    total += m.probability;
    ASSERT_EQ(m.mean.horizon, 6);
    ASSERT_EQ(m.mean.dims, 2);
    std::vector<double> robot, human;
    for (int t = 0; t < 6; ++t) {
      robot.push_back(m.mean.at(t, 0));
      human.push_back(m.mean.at(t, 1));
      EXPECT_GT(m.stddev.at(t, 1), 0.01);
      EXPECT_LT(m.stddev.at(t, 1), 0.2);
    }
    outcomes.insert(world.ClassifyOutcome(robot, human));
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_EQ(outcomes.size(), 6u);
  // At δ = 0.5 and g = 0 the pedestrian mostly walks straight and the robot keeps goal 0.
  const auto best = std::max_element(modes.begin(), modes.end(), [](const auto& a, const auto& b) {
    return a.probability < b.probability;
  });
  std::vector<double> robot, human;
  for (int t = 0; t < 6; ++t) {
    robot.push_back(best->mean.at(t, 0));
    human.push_back(best->mean.at(t, 1));
  }
  EXPECT_EQ(socialnav::OutcomeName(world.ClassifyOutcome(robot, human)), "straight/goal0");
}

TEST(VqVaeSamplerTest, RejectsBadContextsNamingItself) {
  const VqVaeSampler sampler(SmallVqVae().path);
  Rng rng(1);
  SamplerContext no_goal;
  no_goal.Set("behaviour_cue", 0.5);
  const std::string missing = ErrorOf([&] { sampler.Sample(no_goal, 5, rng); });
  EXPECT_THAT(missing, HasSubstr("vqvae: "));
  EXPECT_THAT(missing, HasSubstr("robot_goal"));
  const std::string cue = ErrorOf([&] { sampler.Sample(Context(1.5, 0), 5, rng); });
  EXPECT_THAT(cue, HasSubstr("vqvae: context behaviour_cue = 1.5: must be in [0, 1]"));
  EXPECT_THAT(cue, Not(HasSubstr("socialnav_rules")));
  SamplerContext half_goal = Context(0.5, 0);
  half_goal.Set("robot_goal", 0.5);
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(half_goal, 5, rng); }),
              HasSubstr("robot_goal = 0.5: must be exactly 0 or 1"));
  EXPECT_THAT(ErrorOf([&] { sampler.Modes(Context(-1, 0)); }), HasSubstr("vqvae: "));
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(Context(0.5, 0), 0, rng); }),
              HasSubstr("num_samples = 0"));
}

TEST(VqVaeCheckpointTest, BadFilesGiveClearErrors) {
  const std::string dir = TempPath("bad");
  std::filesystem::create_directories(dir);
  const std::string missing = dir + "/missing.pt";
  EXPECT_THROW(VqVaeSampler{missing}, IoError);
  EXPECT_THAT(ErrorOf([&] { VqVaeSampler{missing}; }), HasSubstr(missing + ": no such model file"));

  const std::string garbage = dir + "/garbage.pt";
  WriteBytes(garbage, "this is not a checkpoint");
  try {
    VqVaeSampler s(garbage);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr(garbage + ": not a hindsight.vqvae/1 checkpoint"));
  }

  const std::string empty = dir + "/empty.pt";
  WriteBytes(empty, "");
  EXPECT_THROW(VqVaeSampler{empty}, InvalidInput);

  const std::string bytes = Slurp(SmallVqVae().path);
  const std::string truncated = dir + "/truncated.pt";
  WriteBytes(truncated, bytes.substr(0, bytes.size() / 2));
  EXPECT_THAT(ErrorOf([&] { VqVaeSampler{truncated}; }),
              HasSubstr(truncated + ": not a hindsight.vqvae/1 checkpoint"));

  // Another kind of checkpoint: the CVAE's.
  EXPECT_THAT(ErrorOf([&] { VqVaeSampler{testing::SmallCvae().path}; }),
              HasSubstr("format \"hindsight.cvae/1\": expected \"hindsight.vqvae/1\""));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hindsight::learned::planners
