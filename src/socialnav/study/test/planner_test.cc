#include "socialnav/study/planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/test/error_of.h"
#include "perception/register.h"
#include "perception/world.h"
#include "socialnav/study/test/fake_planner.h"
#include "socialnav/world/register.h"

namespace hindsight::socialnav::study {
namespace {

using ::hindsight::testing::ErrorOf;
using socialnav::HumanGoal;
using testing::Constant;
using testing::FakePlanner;
using ::testing::HasSubstr;

// Four samples whose robot heading is constant over the 6 steps: -0.2, 0, 0,
// 0.2 rad; the human walks its nominal paths left, straight, straight, right.
FakePlanner FourSamples() {
  const socialnav::SocialNavWorld& w = StudyWorld();
  return FakePlanner(
      {Constant(-0.2), Constant(0.0), Constant(0.0), Constant(0.2)},
      {w.NominalHumanHeadings(HumanGoal::kLeft), w.NominalHumanHeadings(HumanGoal::kStraight),
       w.NominalHumanHeadings(HumanGoal::kStraight), w.NominalHumanHeadings(HumanGoal::kRight)});
}

TEST(PlannerTest, MostLikelyRobotPlanIsTheDensestSampleByHand) {
  // Robot-only KDE per step, D = 1, S = 4: the circular mean is 0, sigma =
  // sqrt((0.04 + 0 + 0 + 0.04) / 3) = 0.163299, Scott h = sigma * 4^(-1/5) =
  // 0.123758. At q = 0: p = (2 phi(0) + 2 phi(0.2 / h)) / (4 h), so
  // L = 6 log p = 4.302643; at q = +-0.2: p = (phi(0) + 2 phi(0.2 / h) +
  // phi(0.4 / h)) / (4 h), L = 1.324197.
  const FakePlanner planner = FourSamples();
  const JointActionSamples samples = DrawPlannerSamples(planner, {0.5, 0}, 4, /*sample_seed=*/7);
  const std::vector<double> l = RobotPlanLogLikelihoods(samples);
  ASSERT_EQ(l.size(), 4u);
  EXPECT_NEAR(l[0], 1.3241966, 1e-6);
  EXPECT_NEAR(l[1], 4.3026434, 1e-6);
  EXPECT_NEAR(l[2], 4.3026434, 1e-6);
  EXPECT_NEAR(l[3], 1.3241966, 1e-6);
  // Samples 1 and 2 tie exactly: the lower index.
  EXPECT_EQ(MostLikelyRobotPlan(samples), 1);
}

TEST(PlannerTest, TheRobotMarginalIgnoresTheHumanPart) {
  // The same robot headings with other human headings choose the same plan.
  const FakePlanner planner({Constant(0.3), Constant(0.0), Constant(0.31)},
                            {Constant(3.0), Constant(-2.0), Constant(1.0)});
  const JointActionSamples samples = DrawPlannerSamples(planner, {0.5, 0}, 3, 1);
  EXPECT_EQ(RobotOnlySamples(samples).dims(), 1);
  EXPECT_EQ(MostLikelyRobotPlan(samples), 0);  // 0.3 and 0.31 support each other
}

TEST(PlannerTest, PredictHumanGoalCountsTheSamplesPerGoal) {
  const JointActionSamples samples = DrawPlannerSamples(FourSamples(), {0.5, 0}, 4, 0);
  const HumanGoalPrediction p = PredictHumanGoal(samples, StudyWorld());
  EXPECT_DOUBLE_EQ(p.fractions[0], 0.25);
  EXPECT_DOUBLE_EQ(p.fractions[1], 0.5);
  EXPECT_DOUBLE_EQ(p.fractions[2], 0.25);
  EXPECT_EQ(p.goal, HumanGoal::kStraight);
}

TEST(PlannerTest, MostFrequentGoalBreaksTiesTowardsTheLowerGoal) {
  EXPECT_EQ(MostFrequentGoal({0.4, 0.2, 0.4}), HumanGoal::kLeft);
  EXPECT_EQ(MostFrequentGoal({0.2, 0.4, 0.4}), HumanGoal::kStraight);
  EXPECT_EQ(MostFrequentGoal({0.0, 0.0, 1.0}), HumanGoal::kRight);
}

TEST(PlannerTest, DecideExecutesTheMostLikelySampleAndRecordsThePrediction) {
  const PlannerDecision d = Decide(FourSamples(), StudyWorld(), {0.5, 0}, 4, 3);
  EXPECT_EQ(d.executed_sample, 1);
  EXPECT_EQ(d.robot_headings_rad, Constant(0.0));
  EXPECT_EQ(d.prediction.goal, HumanGoal::kStraight);
  EXPECT_EQ(d.digest, SamplesDigest(d.samples));
}

TEST(PlannerTest, SamplesDigestIsFnv1aOfShapeAndValues) {
  JointActionSamples s;
  s.num_samples = 1;
  s.horizon = 1;
  s.robot_dims = {{"r", true}};
  s.human_dims = {{"h", true}};
  s.values = {0.0, 1.0};
  // Python: FNV-1a 64 of struct.pack('<QQQdd', 1, 1, 2, 0.0, 1.0).
  EXPECT_EQ(SamplesDigest(s), "fnv1a64:f4ac5fa09bbfe336");
  s.values[1] = std::nextafter(1.0, 2.0);
  EXPECT_NE(SamplesDigest(s), "fnv1a64:f4ac5fa09bbfe336");
}

TEST(PlannerTest, SamplesReplayBitForBitFromTheirSeed) {
  const FakePlanner jittery({Constant(0.0)}, {Constant(0.0)}, /*jitter=*/0.1);
  const JointActionSamples a = DrawPlannerSamples(jittery, {0.5, 0}, 20, 11);
  const JointActionSamples b = DrawPlannerSamples(jittery, {0.5, 0}, 20, 11);
  const JointActionSamples c = DrawPlannerSamples(jittery, {0.5, 0}, 20, 12);
  EXPECT_EQ(a.values, b.values);
  EXPECT_NE(a.values, c.values);
  EXPECT_EQ(SamplesDigest(a), SamplesDigest(b));
  EXPECT_NE(SamplesDigest(a), SamplesDigest(c));
}

TEST(PlannerTest, TheRuleSamplerFitsTheWorldAndThePerceptionSamplerDoesNot) {
  socialnav::RegisterRuleSamplers();
  perception::RegisterRuleSamplers();
  EXPECT_EQ(CheckPlannerFitsWorld(*MakeSocialNavPlanner("socialnav-rules"), StudyWorld()), "");
  const std::string why = CheckPlannerFitsWorld(perception::PerceptionRuleSampler(), StudyWorld());
  EXPECT_THAT(why, HasSubstr("expected horizon = 6, robot dims [robot_heading_rad (angle)]"));
  EXPECT_THAT(ErrorOf([] { MakeSocialNavPlanner("perception-rules"); }),
              HasSubstr("planner \"perception-rules\" (perception_rules) does not fit the "
                        "social-navigation world"));
  EXPECT_THAT(ErrorOf([] { MakeSocialNavPlanner("nosuch"); }), HasSubstr("unknown sampler"));
  // A robot dimension of another name does not fit either.
  const FakePlanner turn_rate({Constant(0.0)}, {Constant(0.0)}, 0.0, "turn_rate_radps");
  EXPECT_THAT(CheckPlannerFitsWorld(turn_rate, StudyWorld()),
              HasSubstr("robot dims [turn_rate_radps (angle)]"));
  EXPECT_THAT(ErrorOf([&] {
                Decide(turn_rate, StudyWorld(), {0.5, 0}, 2, 0);
              }),
              HasSubstr("does not fit"));
}

}  // namespace
}  // namespace hindsight::socialnav::study
