// The evaluation functions on the rule-based samplers (the data-generating
// processes themselves, so they must match their own analytic figures) and on
// deliberately wrong samplers (so the checks can fail).
#include "learned/planners/evaluation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/test/error_of.h"

namespace hindsight::learned::planners {
namespace {

using ::hindsight::testing::ErrorOf;
using perception::PerceptionRuleSampler;
using perception::PerceptionWorld;
using socialnav::RuleBasedGenerator;
using socialnav::SocialNavRuleSampler;
using ::testing::HasSubstr;

// A perception sampler that reads the bit the wrong way round.
class FlippedBitSampler final : public JointSampler {
 public:
  std::string name() const override { return "flipped"; }
  int horizon() const override { return rules_.horizon(); }
  std::vector<ActionDim> robot_dims() const override { return rules_.robot_dims(); }
  std::vector<ActionDim> human_dims() const override { return {}; }

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                              Rng& rng) const override {
    const bool bit = PerceptionRuleSampler::SensorBitFrom(context);
    return rules_.Sample(PerceptionRuleSampler::ToSamplerContext(!bit), num_samples, rng);
  }

 private:
  PerceptionRuleSampler rules_;
};

// The social-navigation generator with twice the heading noise.
SocialNavRuleSampler NoisierRules() {
  socialnav::SocialNavWorldOptions w;
  w.robot_controller.noise_stddev_rad = 0.1;
  w.human_controller.noise_stddev_rad = 0.1;
  return SocialNavRuleSampler(RuleBasedGenerator(socialnav::SocialNavWorld(w)));
}

TEST(CompareOutcomeFrequenciesTest, TheGeneratorMatchesItsOwnExpectedFrequencies) {
  const RuleBasedGenerator generator;
  const SocialNavRuleSampler rules(generator);
  const OutcomeFrequencyComparison c = CompareOutcomeFrequencies(rules, generator, 2000, 5, 1);
  EXPECT_EQ(c.num_samples, 10000);
  EXPECT_EQ(c.expected, generator.ExpectedOutcomeFrequencies());
  double total = 0.0;
  for (double p : c.model) total += p;
  EXPECT_NEAR(total, 1.0, 1e-12);
  // Sampling error: sd <= sqrt(0.3 * 0.7 / 10000) = 0.0046 per outcome.
  EXPECT_LT(c.MaxAbsDifference(), 0.02);
}

TEST(CompareOutcomeFrequenciesTest, AtAContextMatchesTheExactConditional) {
  const RuleBasedGenerator generator;
  const SocialNavRuleSampler rules(generator);
  for (const socialnav::SocialNavContext context :
       {socialnav::SocialNavContext{0.5, 0}, socialnav::SocialNavContext{0.9, 0}}) {
    const OutcomeFrequencyComparison c =
        CompareOutcomeFrequenciesAt(rules, generator, context, 5000, 2);
    EXPECT_EQ(c.expected, generator.OutcomeProbabilitiesGiven(context));
    EXPECT_LT(c.MaxAbsDifference(), 0.025) << context.behaviour_cue;
  }
}

TEST(CompareOutcomeFrequenciesTest, DetectsASamplerThatIgnoresTheCue) {
  // The generator at δ = 0.5 for every context: mostly straight, so the
  // marginal frequencies (a third each way) are far off.
  class FixedCue final : public JointSampler {
   public:
    std::string name() const override { return "fixed_cue"; }
    int horizon() const override { return rules_.horizon(); }
    std::vector<ActionDim> robot_dims() const override { return rules_.robot_dims(); }
    std::vector<ActionDim> human_dims() const override { return rules_.human_dims(); }

   protected:
    JointActionSamples DoSample(const SamplerContext& c, int n, Rng& rng) const override {
      SamplerContext fixed = c;
      fixed.Set("behaviour_cue", 0.5);
      return rules_.Sample(fixed, n, rng);
    }

   private:
    SocialNavRuleSampler rules_;
  } fixed;
  const RuleBasedGenerator generator;
  EXPECT_GT(CompareOutcomeFrequencies(fixed, generator, 500, 4, 1).MaxAbsDifference(), 0.2);
}

TEST(CompareOutcomeFrequenciesTest, RejectsSamplersOfAnotherShapeAndBadCounts) {
  const RuleBasedGenerator generator;
  const PerceptionRuleSampler perception;
  EXPECT_THAT(ErrorOf([&] { CompareOutcomeFrequencies(perception, generator, 10, 1, 0); }),
              HasSubstr("sampler 'perception_rules' has horizon 8 with 1 robot and 0 human dims"));
  const SocialNavRuleSampler rules(generator);
  EXPECT_THAT(ErrorOf([&] { CompareOutcomeFrequencies(rules, generator, 0, 1, 0); }),
              HasSubstr("num_contexts = 0: must be >= 1"));
  EXPECT_THAT(ErrorOf([&] {
                CompareOutcomeFrequenciesAt(rules, generator, {0.5, 0}, 0, 0);
              }),
              HasSubstr("num_samples = 0"));
}

TEST(CompareWithinOutcomeSpreadTest, TheGeneratorMatchesItsOwnData) {
  const RuleBasedGenerator generator;
  const SocialNavRuleSampler rules(generator);
  const auto demos = generator.Generate(400, 3);
  const SpreadComparison s = CompareWithinOutcomeSpread(rules, generator.world(), demos, 5, 4);
  EXPECT_EQ(s.data_count, 400);
  EXPECT_EQ(s.model_count, 2000);
  ASSERT_EQ(s.data_human_rad.size(), 6u);
  // The pedestrian's per-step heading noise is 0.05 rad with gain 0.6: its
  // stationary spread is 0.05 / sqrt(1 - 0.4^2) = 0.055 rad.
  for (int t = 0; t < 6; ++t) {
    EXPECT_NEAR(s.data_human_rad[t], 0.05, 0.01) << t;
    EXPECT_NEAR(s.model_human_rad[t], 0.05, 0.01) << t;
  }
  // The robot's first turn saturates at its turn-rate bound: no spread.
  EXPECT_LT(s.data_robot_rad[0], 1e-9);
  EXPECT_LT(s.MaxLogRatio(), 0.15);
}

TEST(CompareWithinOutcomeSpreadTest, DetectsTwiceTheNoise) {
  const RuleBasedGenerator generator;
  const SocialNavRuleSampler noisier = NoisierRules();
  const auto demos = generator.Generate(300, 3);
  const SpreadComparison s = CompareWithinOutcomeSpread(noisier, generator.world(), demos, 5, 4);
  EXPECT_GT(s.MaxLogRatio(), std::log(1.6));
  for (int t = 0; t < 6; ++t) EXPECT_GT(s.model_human_rad[t], 1.6 * s.data_human_rad[t]) << t;
}

TEST(CompareWithinOutcomeSpreadTest, RejectsNoDemos) {
  const RuleBasedGenerator generator;
  const SocialNavRuleSampler rules(generator);
  EXPECT_THAT(ErrorOf([&] { CompareWithinOutcomeSpread(rules, generator.world(), {}, 1, 0); }),
              HasSubstr("no demos"));
}

TEST(TabulateCodesTest, HandWorkedPurityUsageAndMajority) {
  // Code 0: outcomes {2, 2} (pure); code 1: {3, 4, 3} (2 of 3); code 2: unused.
  const std::vector<int> codes = {0, 0, 1, 1, 1}, outcomes = {2, 2, 3, 4, 3};
  const CodeOutcomeTable t = TabulateCodes(codes, outcomes, 3);
  EXPECT_DOUBLE_EQ(t.purity, 4.0 / 5.0);
  EXPECT_EQ(t.usage, (std::vector<double>{0.4, 0.6, 0.0}));
  EXPECT_EQ(t.majority, (std::vector<int>{2, 3, -1}));
  EXPECT_EQ(t.counts[1][3], 2);
  EXPECT_EQ(t.counts[1][4], 1);
}

TEST(TabulateCodesTest, MajorityTiesGoToTheLowerOutcome) {
  const std::vector<int> codes = {0, 0}, outcomes = {5, 1};
  EXPECT_EQ(TabulateCodes(codes, outcomes, 1).majority, (std::vector<int>{1}));
  EXPECT_DOUBLE_EQ(TabulateCodes(codes, outcomes, 1).purity, 0.5);
}

TEST(TabulateCodesTest, RejectsBadInputs) {
  const std::vector<int> one = {0}, two = {0, 1}, big = {7};
  EXPECT_THAT(ErrorOf([&] { TabulateCodes(one, two, 2); }), HasSubstr("1 codes and 2 outcomes"));
  EXPECT_THAT(ErrorOf([&] { TabulateCodes({}, {}, 2); }), HasSubstr("0 codes and 0 outcomes"));
  EXPECT_THAT(ErrorOf([&] { TabulateCodes(big, one, 2); }), HasSubstr("codes[0] = 7"));
  EXPECT_THAT(ErrorOf([&] { TabulateCodes(one, big, 2); }), HasSubstr("outcomes[0] = 7"));
  EXPECT_THAT(ErrorOf([&] { TabulateCodes(one, one, 0); }), HasSubstr("num_codes = 0"));
}

TEST(MeasureGoalReachingTest, TheDemonstratorReachesItsGoalsAndAFlippedOneDoesNot) {
  const PerceptionWorld world;
  const GoalReachRates good = MeasureGoalReaching(PerceptionRuleSampler(world), world, 300, 1);
  EXPECT_EQ(good.samples_per_bit, 300);
  for (int bit = 0; bit < 2; ++bit) {
    EXPECT_GE(good.correct_goal[bit], 0.99) << bit;
    EXPECT_EQ(good.no_goal[bit], 0.0) << bit;
  }
  const GoalReachRates bad = MeasureGoalReaching(FlippedBitSampler(), world, 300, 1);
  for (int bit = 0; bit < 2; ++bit) EXPECT_LE(bad.correct_goal[bit], 0.01) << bit;
}

TEST(MeasureGoalReachingTest, RejectsSocialNavSamplers) {
  const PerceptionWorld world;
  EXPECT_THAT(ErrorOf([&] { MeasureGoalReaching(SocialNavRuleSampler(), world, 10, 0); }),
              HasSubstr("expected horizon 8 with 1 robot and 0 human dims"));
  EXPECT_THAT(ErrorOf([&] { MeasureGoalReaching(PerceptionRuleSampler(), world, 0, 0); }),
              HasSubstr("samples_per_bit = 0"));
}

TEST(MeasureSamplesPerSecondTest, IsPositive) {
  const PerceptionRuleSampler rules;
  EXPECT_GT(MeasureSamplesPerSecond(rules, PerceptionRuleSampler::ToSamplerContext(true), 10, 0.01),
            0.0);
}

}  // namespace
}  // namespace hindsight::learned::planners
