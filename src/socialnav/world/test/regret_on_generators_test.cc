// Generalized regret (generative/) run on the rule-based generators themselves
// ("the planner = the data-generating process"): the paper's qualitative
// social-navigation cases, before any learned model exists (the perception
// deployments' counterpart is in perception/test/world_test.cc).
#include <gtest/gtest.h>

#include <vector>

#include "generative/generalized_regret.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav {
namespace {

ActionTrajectory OneDim(const std::vector<double>& headings_rad) {
  ActionTrajectory t;
  t.horizon = static_cast<int>(headings_rad.size());
  t.dims = 1;
  t.values = headings_rad;
  return t;
}

// Average generalized regret (250 samples, box ±0.1 rad, Scott bandwidths) of
// the robot executing its nominal trajectory to `executed_goal` in context
// (δ, g^R = 0) while the pedestrian walks its nominal path to `human`; the
// candidates are the planner's own samples.
double SocialNavRegret(double behaviour_cue, int executed_goal, HumanGoal human) {
  const SocialNavRuleSampler sampler;
  const SocialNavWorld& world = sampler.generator().world();
  Rng rng(0);
  const JointActionSamples samples =
      sampler.Sample(SocialNavRuleSampler::ToSamplerContext({behaviour_cue, 0}), 250, rng);
  return ComputeGeneralizedRegret(samples, RobotTrajectories(samples),
                                  OneDim(world.NominalRobotHeadings(executed_goal)),
                                  OneDim(world.NominalHumanHeadings(human)))
      .avg;
}

TEST(RegretOnGeneratorsTest, MispredictionIntoCloseProximityScoresHighest) {
  const SocialNavWorld world;
  // Correct prediction: cue straight, the pedestrian walks straight, the robot
  // keeps goal 0.
  const double nominal = SocialNavRegret(0.5, 0, HumanGoal::kStraight);
  // A misprediction that does not matter: the cue says left, the pedestrian
  // walks straight; goal 0 was right either way.
  const double harmless = SocialNavRegret(0.15, 0, HumanGoal::kStraight);
  // A misprediction that leads to close proximity: the cue says straight, the
  // pedestrian turns right into the robot's path to goal 0.
  const double harmful = SocialNavRegret(0.5, 0, HumanGoal::kRight);
  ASSERT_TRUE(world.CloseProximity(world.NominalRobotHeadings(0),
                                   world.NominalHumanHeadings(HumanGoal::kRight)));
  EXPECT_LT(nominal, 0.05);
  EXPECT_LT(harmless, 0.05);
  EXPECT_GT(harmful, 0.25);
  // Measured (seed 0): 0.000, 0.024, 0.411; the paper's VQ-VAE: 0.078, 0.053, 0.307.
  // Taking the backup in that case is what the planner would do in hindsight.
  EXPECT_LT(SocialNavRegret(0.5, 1, HumanGoal::kRight), 0.05);
}

}  // namespace
}  // namespace hindsight::socialnav
