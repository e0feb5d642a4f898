#include "driving/reward/tpp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/error.h"
#include "driving/reward/test/random_traffic.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// A context with the ego at the origin driving +x at `speed`, H rows.
RewardContext Context(int horizon, double speed, std::span<const AgentFuture> others,
                      const LaneLocator* lanes = nullptr) {
  RewardContext ctx;
  ctx.ego_now = {0, 0, 0, speed};
  ctx.ego_size = {4.0, 2.0};
  ctx.dt_s = 0.1;
  ctx.horizon = horizon;
  ctx.others = others;
  ctx.lanes = lanes;
  return ctx;
}

AgentFuture StillAgent(double x, double y, int horizon) {
  AgentFuture f;
  f.size = {4.0, 2.0};
  f.states.assign(horizon, State{x, y, 0, 0});
  f.observed.assign(horizon, 1);
  return f;
}

TEST(TppParamsTest, DefaultsAreThoseOfTheDesign) {
  const TppParams p;
  EXPECT_EQ(p.w_collision, 10);
  EXPECT_EQ(p.w_lane, 1);
  EXPECT_EQ(p.w_progress, 0.3);
  EXPECT_EQ(p.w_control, 0.05);
  EXPECT_EQ(p.collision_sharpness, 4);
  EXPECT_NO_THROW(TppParams::FromList(p.ToList(), "x"));
}

TEST(TppParamsTest, OmittedParametersTakeDefaults) {
  const auto p = TppParams::FromList({{"w_lane", 2.5}}, "f.json");
  EXPECT_EQ(p.w_lane, 2.5);
  EXPECT_EQ(p.w_collision, 10);
}

TEST(TppParamsTest, UnknownOrBadParameterNamesItself) {
  try {
    TppParams::FromList({{"w_colision", 3}}, "f.json");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("f.json: reward.params.w_colision = 3"));
  }
  EXPECT_THROW(TppParams::FromList({{"collision_sharpness", -1}}, "f"), InvalidInput);
}

TEST(TppRewardTest, CollisionIsMeanKernelOverStepsWithUnobservedContributingNothing) {
  // Other box touching the ego (gap 0: centres 4 m apart, half-lengths 2 + 2)
  // at both steps: σ(0) = 0.5 each, collision = (0.5 + 0.5)/2.
  const int H = 2;
  std::vector<AgentFuture> others{StillAgent(4.0, 0.0, H)};
  const std::vector<State> cand(H, State{0, 0, 0, 0});
  TppReward reward(TppParams{});
  EXPECT_DOUBLE_EQ(reward.Terms(Context(H, 0, others), cand).collision, 0.5);
  // Unobserved at the second step: (0.5 + 0)/2, the divisor stays H.
  others[0].observed[1] = 0;
  EXPECT_DOUBLE_EQ(reward.Terms(Context(H, 0, others), cand).collision, 0.25);
  // 10 m apart: gap 6 m, σ(-4·6) per step.
  others = {StillAgent(10.0, 0.0, H)};
  EXPECT_NEAR(reward.Terms(Context(H, 0, others), cand).collision, Sigmoid(-24), 1e-20);
}

TEST(TppRewardTest, LaneTermIsExcessOverTheFreeHalfWidth) {
  // Lane along y = 0, 3.6 m wide, ego 2 m wide: free half-width 0.8 m.
  RoadMap map;
  map.lanes.push_back({"l0", {{-50, 0}, {50, 0}}, 3.6, std::nullopt, std::nullopt, {}, {}});
  const LaneLocator lanes(map);
  const std::vector<State> cand{{1, 1.0, 0, 0}, {2, 0.5, 0, 0}};  // excess 0.2, then 0
  TppReward reward(TppParams{});
  EXPECT_NEAR(reward.Terms(Context(2, 0, {}, &lanes), cand).lane, 0.1, 1e-15);
  EXPECT_EQ(reward.Terms(Context(2, 0, {}), cand).lane, 0.0);  // no lanes, no term
}

TEST(TppRewardTest, ProgressSaturatesWithSpeedTimesHorizon) {
  TppReward reward(TppParams{});
  // v0 = 10, H = 2, dt = 0.1: d_sat = 2 m; 2 m travelled -> (2/π)·atan(1) = 0.5.
  const std::vector<State> cand{{1, 0, 0, 10}, {2, 0, 0, 10}};
  EXPECT_NEAR(reward.Terms(Context(2, 10, {}), cand).progress, 0.5, 1e-15);
  // v0 = 1 is below the floor of 2 m/s: d_sat = 2·2·0.1 = 0.4 m, 2 m travelled.
  EXPECT_NEAR(reward.Terms(Context(2, 1, {}), cand).progress, 2 / std::numbers::pi * std::atan(5.0),
              1e-15);
}

TEST(TppRewardTest, ControlIsMeanSquaredAccelerationAndWrappedYawRate) {
  TppReward reward(TppParams{});
  // e0 = (v 10, ψ 0); e1 = (11, 0.1): a = 10, ψ̇ = 1; e2 = e1: zero. (100 + 1 + 0)/2.
  const std::vector<State> cand{{1, 0, 0.1, 11}, {2, 0, 0.1, 11}};
  EXPECT_NEAR(reward.Terms(Context(2, 10, {}), cand).control, 50.5, 1e-9);
  // Heading across ±π: from π - 0.05 to -π + 0.05 is a 0.1 rad turn, 1 rad/s.
  RewardContext ctx = Context(1, 0, {});
  ctx.ego_now.heading_rad = std::numbers::pi - 0.05;
  const std::vector<State> turn{{0, 0, -std::numbers::pi + 0.05, 0}};
  EXPECT_NEAR(reward.Terms(ctx, turn).control, 1.0, 1e-9);
}

TEST(TppRewardTest, RewardCombinesTermsWithTheirWeights) {
  const int H = 2;
  std::vector<AgentFuture> others{StillAgent(4.0, 0.0, H)};
  const std::vector<State> cand{{1, 0, 0, 10}, {2, 0, 0, 10}};
  TppParams p;
  p.w_collision = 2, p.w_lane = 0, p.w_progress = 3, p.w_control = 0.5;
  TppReward reward(p);
  const auto t = reward.Terms(Context(H, 10, others), cand);
  EXPECT_DOUBLE_EQ(t.reward, -(2 * t.collision + 0.5 * t.control) + 3 * t.progress);
  EXPECT_GT(t.collision, 0);
}

TEST(TppRewardTest, FastEvaluationMatchesExactOnRandomTraffic) {
  std::mt19937_64 rng(1234);
  RoadMap map;
  for (int l = 0; l < 3; ++l) {
    std::vector<Point2> line;
    for (int i = 0; i <= 40; ++i) line.push_back({i * 5.0 - 50, 3.6 * l + 2 * std::sin(i * 0.2)});
    map.lanes.push_back({"l" + std::to_string(l), line, 3.6, {}, {}, {}, {}});
  }
  const LaneLocator lanes(map);
  TppReward reward(TppParams{});
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const int H = 30, K = 20;
    const test::RandomTraffic t = test::DrawTraffic(rng, {});
    const std::vector<AgentFuture>& others = t.others;
    const std::vector<State>& cands = t.candidates;
    const RewardContext ctx = Context(H, 10, others, &lanes);
    std::vector<double> fast(K), exact(K);
    reward.Evaluate(ctx, cands, fast);
    reward.EvaluateExact(ctx, cands, exact);
    for (int k = 0; k < K; ++k) worst = std::max(worst, std::abs(fast[k] - exact[k]));
  }
  EXPECT_LE(worst, 1e-12);  // skipped mass <= 1e-18: only summation order differs
}

// With one other agent the skip distance is d_cut = ln(1e18 · w_collision)/κ
// ≈ 10.9 m beyond the ego's circumradius. An agent 20 m ahead (gap 16 m) is
// skipped by the fast path (its exact kernel σ(-64) ≈ 1.6e-28 is not zero);
// one 8 m ahead (gap 4 m) is not. Both rewards equal the exact ones to 1e-15.
TEST(TppRewardTest, FastPathSkipsOnlyNegligiblyCloseAgents) {
  const int H = 3;
  const std::vector<State> cand(H, State{0, 0, 0, 0});
  TppReward reward(TppParams{});
  for (double x : {8.0, 20.0}) {
    std::vector<AgentFuture> others{StillAgent(x, 0.0, H)};
    const RewardContext ctx = Context(H, 0, others);
    std::vector<double> fast(1), exact(1);
    reward.Evaluate(ctx, cand, fast);
    reward.EvaluateExact(ctx, cand, exact);
    EXPECT_NEAR(fast[0], exact[0], 1e-15) << x;
    const double collision = reward.Terms(ctx, cand).collision;
    EXPECT_NEAR(collision, Sigmoid(-4 * (x - 4.0)), 1e-30) << x;
    EXPECT_GT(collision, 0.0);
  }
  // The far agent's contribution is below float64 resolution of the reward:
  // skipping it leaves the reward bit-identical to the no-agent reward.
  std::vector<AgentFuture> far{StillAgent(20.0, 0.0, H)};
  std::vector<double> with_far(1), without(1);
  reward.Evaluate(Context(H, 0, far), cand, with_far);
  reward.Evaluate(Context(H, 0, {}), cand, without);
  EXPECT_EQ(with_far[0], without[0]);
}

TEST(RewardRegistryTest, CreatesTppAndRejectsUnknownNames) {
  EXPECT_EQ(CreateReward("tpp", {}, "f")->name(), "tpp");
  try {
    CreateReward("nope", {}, "f.json");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("reward.name = \"nope\": not a registered reward"));
    EXPECT_THAT(e.what(), HasSubstr("tpp"));
  }
}

}  // namespace
}  // namespace hindsight
