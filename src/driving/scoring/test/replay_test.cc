#include "driving/scoring/replay.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "driving/reward/tpp.h"
#include "driving/scoring/scorer.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

// No lanes, no other agent in reach: R = 0.3·progress − 0.05·control.
// The ego is at the origin at 10 m/s; H = 10, dt = 0.1 s, so d_sat = 10 m.
//   candidate 0 "go": 1 m per step at 10 m/s -> ‖p_H − p_0‖ = 10 m,
//       progress = (2/π)·atan(1) = 0.5, control = 0, R = 0.15.
//   candidate 1 "stay": stays at the origin at 10 m/s -> progress 0, R = 0.
// Executed: "stay". With β = 1: P(go) = e^0.15 / (e^0.15 + 1) = σ(0.15).
Deployment GoOrStay() {
  Deployment d;
  d.scene = "go-or-stay";
  d.dt_s = 0.1;
  d.reward = {"tpp", {}};
  Agent ego{"ego", "vehicle", {4.0, 2.0}, true, {}, {}};
  for (int s = 0; s < 20; ++s) ego.rows.push_back({0, 0, 0, 10}), ego.observed.push_back(1);
  d.agents = {ego};
  Replan r;
  r.step = 0;
  r.num_candidates = 2;
  r.horizon = 10;
  for (int h = 1; h <= 10; ++h) r.candidates.push_back({1.0 * h, 0, 0, 10});
  for (int h = 1; h <= 10; ++h) r.candidates.push_back({0, 0, 0, 10});
  r.executed = 1;
  d.replans.push_back(r);
  return d;
}

TEST(ReplayOptionsTest, DefaultsAreValidAndBadBetaNamesItself) {
  EXPECT_EQ(ReplayOptions{}.Validate(), "");
  ReplayOptions o;
  o.beta = -0.5;
  EXPECT_THAT(o.Validate(), HasSubstr("beta = -0.5"));
  o.beta = std::nan("");
  EXPECT_THAT(o.Validate(), HasSubstr("must be finite"));
  EXPECT_THROW(ReplayScene(GoOrStay(), o), InvalidInput);
}

TEST(ReplayTest, HandWorkedGoOrStay) {
  const std::vector<ReplanReplay> replay = ReplayScene(GoOrStay(), ReplayOptions{});
  ASSERT_EQ(replay.size(), 1u);
  const ReplanReplay& r = replay[0];
  ASSERT_EQ(r.rewards.size(), 2u);
  EXPECT_NEAR(r.rewards[0], 0.15, 1e-15);
  EXPECT_NEAR(r.rewards[1], 0.0, 1e-15);
  const double p_go = 1.0 / (1.0 + std::exp(-0.15));  // 0.5374298453437496
  EXPECT_NEAR(p_go, 0.5374298453437496, 1e-15);
  EXPECT_NEAR(r.probabilities[0], p_go, 1e-15);
  EXPECT_NEAR(r.probabilities[1], 1 - p_go, 1e-15);
  EXPECT_EQ(r.regret.executed, 1);
  EXPECT_EQ(r.regret.best, 0);
  EXPECT_NEAR(r.regret.rm, 0.15, 1e-15);
  EXPECT_NEAR(r.regret.grm, 2 * p_go - 1, 1e-15);  // = tanh(0.075) = 0.0748596906875
  EXPECT_NEAR(r.regret.grm, 0.0748596906874992, 1e-14);
  EXPECT_EQ(r.regret.p_best, r.probabilities[0]);
  EXPECT_EQ(r.regret.p_exec, r.probabilities[1]);
}

TEST(ReplayTest, BetaSharpensTheProbabilities) {
  ReplayOptions o;
  o.beta = 0.0;
  const ReplanReplay uniform = ReplayScene(GoOrStay(), o)[0];
  EXPECT_EQ(uniform.probabilities[0], 0.5);
  EXPECT_EQ(uniform.regret.grm, 0.0);
  EXPECT_NEAR(uniform.regret.rm, 0.15, 1e-15);  // RM does not depend on beta
  o.beta = 20.0;
  const ReplanReplay sharp = ReplayScene(GoOrStay(), o)[0];
  EXPECT_NEAR(sharp.probabilities[0], 1.0 / (1.0 + std::exp(-3.0)), 1e-14);
}

// The futures skip the ego wherever it is in the agent list, start at
// step + 1 and are masked past the end of an agent's rows.
TEST(ObservedFuturesTest, SkipTheEgoStartAfterTheStepAndMaskTheEnd) {
  Deployment d = GoOrStay();
  Agent human{"h", "pedestrian", {0.5, 0.5}, false, {}, {}};
  for (int s = 0; s < 5; ++s)
    human.rows.push_back({50.0 + s, 3, 0, 1}), human.observed.push_back(1);
  human.observed[3] = 0;
  d.agents.insert(d.agents.begin(), human);  // ego is now agents[1]
  d.replans[0].step = 1;
  const std::vector<AgentFuture> f = ObservedFutures(d, d.replans[0], d.ego_index());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].size.length_m, 0.5);
  ASSERT_EQ(f[0].states.size(), 10u);
  EXPECT_EQ(f[0].states[0].x_m, 52.0);  // row h = 0 is step 2
  EXPECT_EQ(f[0].observed, (std::vector<std::uint8_t>{1, 0, 1, 0, 0, 0, 0, 0, 0, 0}));
}

// The scorer is a reduction of the replay: its per-replan GRM / RM / r_exec
// are the replay's, bit for bit.
TEST(ReplayTest, ScorerStepsAreTheReplay) {
  Deployment d = GoOrStay();
  Agent human{"a1", "vehicle", {4.5, 1.9}, false, {}, {}};
  for (int s = 0; s < 20; ++s) human.rows.push_back({8.0, 0.5, 0, 0}), human.observed.push_back(1);
  d.agents.push_back(human);
  d.replans.push_back(d.replans[0]);
  d.replans[1].step = 5;
  d.replans[1].executed = 0;
  ScoreOptions so;
  so.keep_steps = true;
  so.metrics = MetricSet::Parse("grm,rm");
  so.beta = 2.0;
  const SceneScores s = ScoreDeployment(d, so);
  ReplayOptions ro;
  ro.beta = 2.0;
  const std::vector<ReplanReplay> replay = ReplayScene(d, ro);
  ASSERT_EQ(replay.size(), 2u);
  const std::size_t cols = StepColumns(so.metrics).size();  // grm, rm, r_exec, r_best, best
  for (std::size_t t = 0; t < 2; ++t) {
    EXPECT_EQ(s.step_values[t * cols + 0], replay[t].regret.grm);
    EXPECT_EQ(s.step_values[t * cols + 1], replay[t].regret.rm);
    EXPECT_EQ(s.step_values[t * cols + 2], replay[t].regret.r_exec);
    EXPECT_EQ(s.step_values[t * cols + 4], replay[t].regret.best);
  }
  // The human at x = 8 is in the way of "go": now "stay" is best.
  EXPECT_EQ(replay[0].regret.best, 1);
  EXPECT_GT(replay[1].regret.grm, 0.0);
}

TEST(ReplayTest, ExactAndFastRewardsAgree) {
  Deployment d = GoOrStay();
  Agent human{"a1", "vehicle", {4.5, 1.9}, false, {}, {}};
  for (int s = 0; s < 20; ++s)
    human.rows.push_back({6.0, 2.5, 0.3, 1}), human.observed.push_back(1);
  d.agents.push_back(human);
  ReplayOptions exact, float64;
  exact.precision = RewardPrecision::kReference;
  float64.precision = RewardPrecision::kFloat64;
  const ReplanReplay a = ReplayScene(d, ReplayOptions{})[0];  // float32
  const ReplanReplay b = ReplayScene(d, exact)[0];
  const ReplanReplay c = ReplayScene(d, float64)[0];
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(a.rewards[k], b.rewards[k], 1e-5 * std::max(1.0, std::abs(b.rewards[k])));
    EXPECT_NEAR(c.rewards[k], b.rewards[k], 1e-12);
  }
}

TEST(ReplayTest, SingleCandidateIsCertainAndRegretFree) {
  Deployment d = GoOrStay();
  d.replans[0].num_candidates = 1;
  d.replans[0].candidates.resize(10);
  d.replans[0].executed = 0;
  const ReplanReplay r = ReplayScene(d, ReplayOptions{})[0];
  EXPECT_EQ(r.probabilities, std::vector<double>{1.0});
  EXPECT_EQ(r.regret.grm, 0.0);
  EXPECT_EQ(r.regret.rm, 0.0);
}

TEST(ReplayTest, SceneWithoutReplansReplaysToNothing) {
  Deployment d = GoOrStay();
  d.replans.clear();
  EXPECT_TRUE(ReplayScene(d, ReplayOptions{}).empty());
}

TEST(ReplayTest, UnregisteredRewardNamesTheOriginAndScene) {
  Deployment d = GoOrStay();
  d.reward.name = "mystery";
  try {
    ReplayScene(d, ReplayOptions{}, "logs/a.json");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("logs/a.json: scene \"go-or-stay\""));
    EXPECT_THAT(e.what(), HasSubstr("mystery"));
  }
}

// Two humans with predictions: h1 observed over the whole horizon, its most
// likely mode 1 m off at every row (ADE 1, FDE 1), the other mode exact; h2
// observed in no row of the horizon (skipped). A third human has no
// prediction at all.
TEST(DisplacementTest, PerHumanAndMeanOverHumans) {
  Deployment d = GoOrStay();
  Agent h1{"h1", "vehicle", {4, 2}, false, {}, {}};
  Agent h2{"h2", "vehicle", {4, 2}, false, {}, {}};
  Agent h3{"h3", "vehicle", {4, 2}, false, {}, {}};
  for (int s = 0; s < 20; ++s) {
    h1.rows.push_back({20.0 + s, 3.5, 0, 10}), h1.observed.push_back(1);
    h3.rows.push_back({-20.0, 0, 0, 0}), h3.observed.push_back(1);
  }
  h2.rows.push_back({0, 30, 0, 0}), h2.observed.push_back(1);  // row 0 only: before the horizon
  d.agents = {d.agents[0], h1, h2, h3};
  Replan& r = d.replans[0];
  HumanPrediction p1{1, 2, 10, {0.8, 0.2}, {}};
  for (int h = 1; h <= 10; ++h) p1.modes.push_back({20.0 + h, 4.5});
  for (int h = 1; h <= 10; ++h) p1.modes.push_back({20.0 + h, 3.5});
  HumanPrediction p2{2, 1, 10, {1.0}, std::vector<Point2>(10, Point2{0, 30})};
  r.predictions = {p1, p2};
  const auto per_human = HumanDisplacements(d, r, 5);
  ASSERT_EQ(per_human.size(), 1u);
  EXPECT_EQ(per_human[0].agent, 1);
  EXPECT_EQ(per_human[0].displacement.most_likely_mode, 0);
  EXPECT_NEAR(per_human[0].displacement.errors.ade_m, 1.0, 1e-12);
  EXPECT_NEAR(per_human[0].displacement.errors.min_ade_m, 0.0, 1e-12);
  const auto mean = ReplanDisplacement(d, r, 5);
  ASSERT_TRUE(mean.has_value());
  EXPECT_NEAR(mean->fde_m, 1.0, 1e-12);
  // The scorer's ADE is this one.
  ScoreOptions so;
  so.metrics = MetricSet::Parse("ade");
  EXPECT_EQ(ScoreDeployment(d, so).values[1], mean->ade_m);
  EXPECT_THROW(HumanDisplacements(d, r, 0), InvalidInput);
  r.predictions = {p2};
  EXPECT_FALSE(ReplanDisplacement(d, r, 5).has_value());
}

}  // namespace
}  // namespace hindsight
