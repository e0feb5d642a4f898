#include "socialnav/world/rule_based.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "core/test/error_of.h"
#include "generative/sampler_registry.h"
#include "socialnav/world/register.h"

namespace hindsight::socialnav {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// |count - n p| within `z` binomial standard deviations.
void ExpectBinomial(int count, int n, double p, double z, const std::string& what) {
  const double sd = std::sqrt(n * p * (1 - p));
  EXPECT_LE(std::abs(count - n * p), z * sd + 1e-9)
      << what << ": " << count << " of " << n << ", expected p = " << p;
}

// The 10 000-trajectory training set of docs/method.md §3, generated once.
const std::vector<SocialNavDemo>& PaperDataset() {
  static const std::vector<SocialNavDemo> demos = RuleBasedGenerator().Generate();
  return demos;
}

bool SameDemo(const SocialNavDemo& a, const SocialNavDemo& b) {
  return a.behaviour_cue == b.behaviour_cue && a.primary_goal == b.primary_goal &&
         a.cue_noise == b.cue_noise && a.human_goal == b.human_goal && a.conflict == b.conflict &&
         a.robot_goal == b.robot_goal && a.robot_headings_rad == b.robot_headings_rad &&
         a.human_headings_rad == b.human_headings_rad;
}

TEST(RuleBasedOptionsTest, DefaultsAreValidAndTheDesigns) {
  const RuleBasedOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.left_threshold, 1.0 / 3.0);
  EXPECT_EQ(o.right_threshold, 2.0 / 3.0);
  EXPECT_EQ(o.switch_probability, 0.8);
  EXPECT_EQ(kPaperDatasetSize, 10000);
}

TEST(RuleBasedOptionsTest, ValidateNamesTheBrokenField) {
  auto broken = [](auto edit) {
    RuleBasedOptions o;
    edit(o);
    return o.Validate();
  };
  EXPECT_THAT(broken([](auto& o) { o.cue_noise_stddev = -0.1; }),
              HasSubstr("cue_noise_stddev = -0.1"));
  EXPECT_THAT(broken([](auto& o) { o.left_threshold = 0.7; }),
              HasSubstr("left_threshold = 0.7: must be in [0, right_threshold"));
  EXPECT_THAT(broken([](auto& o) { o.right_threshold = 1.2; }), HasSubstr("right_threshold = 1.2"));
  EXPECT_THAT(broken([](auto& o) { o.switch_probability = 1.5; }),
              HasSubstr("switch_probability = 1.5: must be in [0, 1]"));
  EXPECT_THAT(broken([](auto& o) { o.goal0_probability = kNaN; }),
              HasSubstr("goal0_probability = nan"));
  RuleBasedOptions bad;
  bad.switch_probability = -1;
  EXPECT_THAT(ErrorOf([&] { RuleBasedGenerator(SocialNavWorld(), bad); }),
              HasSubstr("RuleBasedOptions.switch_probability = -1"));
}

TEST(RuleBasedGeneratorTest, ExpectedFrequenciesInClosedForm) {
  const RuleBasedGenerator gen;
  // P(left) = G(1/3) - G(-2/3), G(x) = x Φ(x/σ) + σ φ(x/σ), σ = 0.1: by hand
  // Φ(3.333) = 0.999571, φ(3.333) = 0.0015423, so G(1/3) = 0.333344 and
  // G(-2/3) < 1e-10.
  const HumanGoalProbabilities ph = gen.ExpectedHumanGoalFrequencies();
  EXPECT_NEAR(ph[0], 0.333344, 2e-6);
  EXPECT_NEAR(ph[2], ph[0], 1e-15);  // mirror symmetry of the thresholds
  EXPECT_NEAR(ph[0] + ph[1] + ph[2], 1.0, 1e-15);
  // Conflicts: (left, goal1) and (right, goal0), each switched with 0.8:
  // left/goal0 = P(left) (1/2 + 1/2 0.8) = 0.9 P(left), left/goal1 = 0.1 P(left).
  const OutcomeProbabilities p = gen.ExpectedOutcomeFrequencies();
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kLeft, 0)], 0.9 * ph[0], 1e-15);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kLeft, 1)], 0.1 * ph[0], 1e-15);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kStraight, 0)], 0.5 * ph[1], 1e-15);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kStraight, 1)], 0.5 * ph[1], 1e-15);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kRight, 0)], 0.1 * ph[2], 1e-15);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kRight, 1)], 0.9 * ph[2], 1e-15);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-15);
}

TEST(RuleBasedGeneratorTest, ClosedFormMatchesNumericalIntegrationOverTheCue) {
  RuleBasedOptions o;
  o.cue_noise_stddev = 0.25;  // wide enough that the edges of [0, 1] matter
  o.left_threshold = 0.2;
  o.right_threshold = 0.9;
  const RuleBasedGenerator gen(SocialNavWorld(), o);
  const int n = 20000;
  HumanGoalProbabilities numeric{};
  for (int i = 0; i < n; ++i) {
    const HumanGoalProbabilities p = gen.HumanGoalProbabilitiesGiven((i + 0.5) / n);
    for (int h = 0; h < 3; ++h) numeric[h] += p[h] / n;
  }
  const HumanGoalProbabilities closed = gen.ExpectedHumanGoalFrequencies();
  for (int h = 0; h < 3; ++h) EXPECT_NEAR(closed[h], numeric[h], 1e-8) << "h = " << h;
}

TEST(RuleBasedGeneratorTest, NoCueNoiseGivesTheThresholdsAsFrequencies) {
  RuleBasedOptions o;
  o.cue_noise_stddev = 0.0;
  o.left_threshold = 0.2;
  o.right_threshold = 0.9;
  const RuleBasedGenerator gen(SocialNavWorld(), o);
  const HumanGoalProbabilities ph = gen.ExpectedHumanGoalFrequencies();
  EXPECT_NEAR(ph[0], 0.2, 1e-15);
  EXPECT_NEAR(ph[1], 0.7, 1e-15);
  EXPECT_NEAR(ph[2], 0.1, 1e-15);
  // The cue alone decides, as in Sample.
  EXPECT_EQ(gen.HumanGoalProbabilitiesGiven(0.1)[0], 1.0);
  EXPECT_EQ(gen.HumanGoalProbabilitiesGiven(0.5)[1], 1.0);
  EXPECT_EQ(gen.HumanGoalProbabilitiesGiven(0.95)[2], 1.0);
  Rng rng(5);
  EXPECT_EQ(gen.Sample({0.95, 0}, rng).human_goal, HumanGoal::kRight);
  EXPECT_EQ(gen.Sample({0.19, 0}, rng).human_goal, HumanGoal::kLeft);
}

TEST(RuleBasedGeneratorTest, ConditionalOutcomeProbabilitiesByHand) {
  const RuleBasedGenerator gen;
  // δ = 0.5, g^R = 0: P(left) = P(right) = Φ(-5/3) = 0.0477904; only the
  // right-going pedestrian conflicts with goal 0.
  const OutcomeProbabilities p = gen.OutcomeProbabilitiesGiven({0.5, 0});
  const double side = 0.0477904;
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kLeft, 0)], side, 1e-7);
  EXPECT_EQ(p[OutcomeId(HumanGoal::kLeft, 1)], 0.0);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kStraight, 0)], 1 - 2 * side, 1e-7);
  EXPECT_EQ(p[OutcomeId(HumanGoal::kStraight, 1)], 0.0);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kRight, 0)], 0.2 * side, 1e-7);
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kRight, 1)], 0.8 * side, 1e-7);
  EXPECT_THAT(ErrorOf([&] {
                gen.OutcomeProbabilitiesGiven({1.5, 0});
              }),
              HasSubstr("behaviour_cue = 1.5: must be in [0, 1]"));
  EXPECT_THAT(ErrorOf([&] {
                gen.OutcomeProbabilitiesGiven({0.5, 3});
              }),
              HasSubstr("robot_goal = 3"));
}

TEST(RuleBasedGeneratorTest, SixOutcomesOccurAtTheirExpectedFrequencies) {
  const std::vector<SocialNavDemo>& demos = PaperDataset();
  ASSERT_EQ(demos.size(), 10000u);
  std::array<int, kNumOutcomes> count{};
  for (const SocialNavDemo& d : demos) ++count[d.outcome()];
  const OutcomeProbabilities p = RuleBasedGenerator().ExpectedOutcomeFrequencies();
  for (int k = 0; k < kNumOutcomes; ++k) {
    EXPECT_GT(count[k], 0) << OutcomeName(k);
    ExpectBinomial(count[k], 10000, p[k], 4.0, OutcomeName(k));
  }
}

TEST(RuleBasedGeneratorTest, ConditionalFrequenciesMatchForAnAmbiguousCue) {
  // δ = 0.3 near the left band edge, g^R = 1 (conflicts with a left-going
  // pedestrian): P(left) = Φ(1/3) = 0.63.
  const RuleBasedGenerator gen;
  const SocialNavContext context{0.3, 1};
  const OutcomeProbabilities p = gen.OutcomeProbabilitiesGiven(context);
  Rng rng(2024);
  const int n = 4000;
  std::array<int, kNumOutcomes> count{};
  for (int i = 0; i < n; ++i) ++count[gen.Sample(context, rng).outcome()];
  for (int k = 0; k < kNumOutcomes; ++k) ExpectBinomial(count[k], n, p[k], 4.0, OutcomeName(k));
  EXPECT_NEAR(p[OutcomeId(HumanGoal::kLeft, 0)], 0.8 * 0.630559, 1e-6);
}

TEST(RuleBasedGeneratorTest, LatentChoicesFollowTheRules) {
  const RuleBasedGenerator gen;
  const SocialNavWorld& world = gen.world();
  int conflicts = 0, switched = 0;
  for (const SocialNavDemo& d : PaperDataset()) {
    const double noisy = d.behaviour_cue + d.cue_noise;
    const HumanGoal expected = noisy < 1.0 / 3   ? HumanGoal::kLeft
                               : noisy > 2.0 / 3 ? HumanGoal::kRight
                                                 : HumanGoal::kStraight;
    ASSERT_EQ(d.human_goal, expected);
    ASSERT_EQ(d.conflict, world.Conflicts(d.human_goal, d.primary_goal));
    ASSERT_GE(d.behaviour_cue, 0.0);
    ASSERT_LT(d.behaviour_cue, 1.0);
    if (!d.conflict) {
      ASSERT_EQ(d.robot_goal, d.primary_goal);
    } else {
      ++conflicts;
      switched += d.robot_goal != d.primary_goal;
    }
  }
  // 1/3 of the pedestrians turn to the side of g^R: about 3333 conflicts.
  ExpectBinomial(conflicts, 10000, 1.0 / 3, 4.0, "conflicts");
  ExpectBinomial(switched, conflicts, 0.8, 4.0, "switched to the backup");
}

TEST(RuleBasedGeneratorTest, TrajectoriesShowTheirOutcomeAndAreFeasible) {
  const RuleBasedGenerator gen;
  const SocialNavWorld& world = gen.world();
  int close = 0, close_expected = 0;
  for (const SocialNavDemo& d : PaperDataset()) {
    ASSERT_EQ(d.robot_headings_rad.size(), 6u);
    ASSERT_EQ(d.human_headings_rad.size(), 6u);
    ASSERT_EQ(world.ClassifyOutcome(d.robot_headings_rad, d.human_headings_rad), d.outcome());
    ASSERT_LE(MaxTurnRate(0.0, d.robot_headings_rad, 0.5), 1.0 + 1e-12);
    // "Close proximity" is exactly the robot keeping a conflicting goal.
    const bool kept_conflict = d.conflict && d.robot_goal == d.primary_goal;
    close += world.CloseProximity(d.robot_headings_rad, d.human_headings_rad);
    close_expected += kept_conflict;
    ASSERT_EQ(world.CloseProximity(d.robot_headings_rad, d.human_headings_rad), kept_conflict);
  }
  EXPECT_EQ(close, close_expected);
  EXPECT_GT(close, 500);  // ≈ 0.2 · 3333
}

TEST(RuleBasedGeneratorTest, BehaviorCueOfTheGeneratedHeadingsRecoversTheHumanGoal) {
  // The hardware's rule applied to generated pedestrians: the first heading
  // tells the goal except when the heading noise (0.05 rad) crosses the band
  // edge at ±0.162 rad (3.2 σ): expected misreads 2 Φ(-3.24) · 2/3 ≈ 0.08 %.
  const SocialNavWorld world;
  int wrong = 0;
  for (const SocialNavDemo& d : PaperDataset()) {
    const double cue = world.BehaviorCue(d.human_headings_rad);
    const HumanGoal read = cue < 1.0 / 3   ? HumanGoal::kLeft
                           : cue > 2.0 / 3 ? HumanGoal::kRight
                                           : HumanGoal::kStraight;
    wrong += read != d.human_goal;
  }
  EXPECT_LT(wrong, 30);
}

TEST(RuleBasedGeneratorTest, ReplaysBitForBitFromTheSeed) {
  const RuleBasedGenerator gen;
  const std::vector<SocialNavDemo> a = gen.Generate(300, 42), b = gen.Generate(300, 42);
  const std::vector<SocialNavDemo> prefix = gen.Generate(20, 42), other = gen.Generate(300, 43);
  int differ = 0;
  for (int i = 0; i < 300; ++i) {
    ASSERT_TRUE(SameDemo(a[i], b[i])) << i;
    if (i < 20) {
      ASSERT_TRUE(SameDemo(a[i], prefix[i])) << i;
    }
    differ += !SameDemo(a[i], other[i]);
  }
  EXPECT_EQ(differ, 300);
  // Sample replays from the Rng state.
  Rng r1(9), r2(9);
  EXPECT_TRUE(SameDemo(gen.Sample({0.4, 1}, r1), gen.Sample({0.4, 1}, r2)));
  // The default data set is seed 0.
  EXPECT_TRUE(SameDemo(PaperDataset()[7], gen.Generate(8, 0)[7]));
}

TEST(RuleBasedGeneratorTest, DegenerateCountsAndBadContexts) {
  const RuleBasedGenerator gen;
  EXPECT_TRUE(gen.Generate(0, 1).empty());
  EXPECT_THAT(ErrorOf([&] { gen.Generate(-1, 1); }), HasSubstr("count = -1"));
  Rng rng(1);
  EXPECT_THAT(ErrorOf([&] { gen.Sample({kNaN, 0}, rng); }), HasSubstr("behaviour_cue = nan"));
  EXPECT_THAT(ErrorOf([&] { gen.Sample({0.5, -1}, rng); }), HasSubstr("robot_goal = -1"));
  // Edges of the cue range are valid.
  EXPECT_NO_THROW(gen.Sample({0.0, 0}, rng));
  EXPECT_NO_THROW(gen.Sample({1.0, 1}, rng));
}

TEST(RuleBasedGeneratorTest, NeverSwitchingOrAlwaysSwitching) {
  RuleBasedOptions never;
  never.switch_probability = 0.0;
  RuleBasedOptions always;
  always.switch_probability = 1.0;
  const RuleBasedGenerator g0(SocialNavWorld(), never), g1(SocialNavWorld(), always);
  EXPECT_EQ(g0.ExpectedOutcomeFrequencies()[OutcomeId(HumanGoal::kRight, 1)],
            0.5 * g0.ExpectedHumanGoalFrequencies()[2]);
  EXPECT_EQ(g1.ExpectedOutcomeFrequencies()[OutcomeId(HumanGoal::kRight, 0)], 0.0);
  Rng rng(4);
  for (int i = 0; i < 50; ++i) {
    const SocialNavDemo d = g1.Sample({0.9, 0}, rng);  // mostly right-going: conflict
    if (d.conflict) {
      EXPECT_EQ(d.robot_goal, 1);
    }
  }
}

TEST(SocialNavRuleSamplerTest, SamplesAreTheGeneratorsInOrderWithTheDocumentedDims) {
  const SocialNavRuleSampler sampler;
  EXPECT_EQ(sampler.name(), "socialnav_rules");
  EXPECT_EQ(sampler.horizon(), 6);
  ASSERT_EQ(sampler.robot_dims().size(), 1u);
  ASSERT_EQ(sampler.human_dims().size(), 1u);
  EXPECT_EQ(sampler.robot_dims()[0].name, "robot_heading_rad");
  EXPECT_TRUE(sampler.robot_dims()[0].is_angle);
  EXPECT_EQ(sampler.human_dims()[0].name, "human_heading_rad");
  EXPECT_TRUE(sampler.human_dims()[0].is_angle);

  const SocialNavContext context{0.7, 0};
  Rng rng(77), again(77), by_hand(77);
  const JointActionSamples s =
      sampler.Sample(SocialNavRuleSampler::ToSamplerContext(context), 250, rng);
  EXPECT_EQ(s.Validate(), "");
  EXPECT_EQ(s.num_samples, 250);
  EXPECT_EQ(s.horizon, 6);
  EXPECT_EQ(s.dims(), 2);
  for (int i = 0; i < 250; ++i) {
    const SocialNavDemo d = sampler.generator().Sample(context, by_hand);
    for (int t = 0; t < 6; ++t) {
      ASSERT_EQ(s.at(i, t, 0), d.robot_headings_rad[t]);
      ASSERT_EQ(s.at(i, t, 1), d.human_headings_rad[t]);
    }
  }
  const JointActionSamples replay =
      sampler.Sample(SocialNavRuleSampler::ToSamplerContext(context), 250, again);
  EXPECT_EQ(replay.values, s.values);
}

TEST(SocialNavRuleSamplerTest, RejectsContextsItCannotServe) {
  const SocialNavRuleSampler sampler;
  Rng rng(1);
  SamplerContext missing;
  missing.Set("behaviour_cue", 0.5);
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(missing, 10, rng); }), HasSubstr("robot_goal"));
  SamplerContext far;
  far.Set("behaviour_cue", 1.5).Set("robot_goal", 0);
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(far, 10, rng); }),
              HasSubstr("behaviour_cue = 1.5: must be in [0, 1]"));
  SamplerContext half;
  half.Set("behaviour_cue", 0.5).Set("robot_goal", 0.5);
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(half, 10, rng); }),
              HasSubstr("robot_goal = 0.5: must be exactly 0 or 1"));
  SamplerContext ok = SocialNavRuleSampler::ToSamplerContext({0.5, 1});
  EXPECT_THAT(ErrorOf([&] { sampler.Sample(ok, 0, rng); }), HasSubstr("num_samples"));
  const SocialNavContext back = SocialNavRuleSampler::ContextFrom(ok);
  EXPECT_EQ(back.behaviour_cue, 0.5);
  EXPECT_EQ(back.robot_goal, 1);
}

TEST(ToJointSamplesTest, LaysOutRobotThenHumanPerStep) {
  const SocialNavWorld world;
  SocialNavDemo d;
  d.robot_headings_rad = {0, 1, 2, 3, 4, 5};
  d.human_headings_rad = {10, 11, 12, 13, 14, 15};
  const JointActionSamples s = ToJointSamples({d, d}, world);
  ASSERT_EQ(s.values.size(), 24u);
  EXPECT_EQ(s.values[0], 0);
  EXPECT_EQ(s.values[1], 10);
  EXPECT_EQ(s.values[2], 1);
  EXPECT_EQ(s.at(1, 5, 1), 15);
  EXPECT_THAT(ErrorOf([&] { ToJointSamples({}, world); }), HasSubstr("no demos"));
  d.human_headings_rad.pop_back();
  EXPECT_THAT(ErrorOf([&] { ToJointSamples({d}, world); }),
              HasSubstr("demos[0] has 6 robot and 5 human heading actions"));
}

TEST(RegisterRuleSamplersTest, NamesTheGeneratorAndRefusesAnArgument) {
  RegisterRuleSamplers();
  EXPECT_EQ(MakeSampler("socialnav-rules")->name(), "socialnav_rules");
  try {
    MakeSampler("socialnav-rules:x");
    FAIL() << "an argument was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("socialnav-rules takes no argument"));
  }
}

}  // namespace
}  // namespace hindsight::socialnav
