#include "driving/scoring/attribution.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "driving/scoring/scorer.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

// The golden log, worked out by hand (docs/explain.md shows it). dt = 1 s,
// H = 1, no lanes, κ = ln 3 so that σ(−κ·d) = 1 / (1 + 3^d): 1/4 at d = 1,
// 1/10 at d = 2, 1/28 at d = 3, 1/244 at d = 5. Every box a 2 x 2 square at
// heading 0, so the gap of two of them is max(|Δx|, |Δy|) − 2.
//   ego at step 0: (0, 0), speed 0.
//   candidate 0 (executed): (0, 0), speed 0:  progress 0, control 0.
//   candidate 1:            (−4, 0), speed 1: progress (2/π)·atan(4 / 2), control 1.
//   a1 at step 1: (3, 0):  gap 1 to candidate 0 (σ = 1/4), 5 to candidate 1 (1/244).
//   a2 at step 1: (1, 4):  gap 2 to candidate 0 (1/10), 3 to candidate 1 (1/28).
// With w_collision 10, w_progress 0.3, w_control 0.05:
//   r_0 = −10·(1/4 + 1/10) = −3.5
//   r_1 = −10·(1/244 + 1/28) + 0.3·(2/π)·atan 2 − 0.05 ≈ −0.2367
// so best = 1 and RM = r_1 − r_0 splits into
//   a1: 10·(1/4 − 1/244) ≈ 2.4590, a2: 10·(1/10 − 1/28) ≈ 0.6429,
//   progress 0.3·(2/π)·atan 2 ≈ 0.2114, control −0.05, lane 0.
// With two candidates GRM = tanh(Δr / 2) (β = 1); removing an agent's
// term from both rewards changes Δr by its RM term: GRM without a1 =
// tanh((RM − 2.4590) / 2), without a2 = tanh((RM − 0.6429) / 2).
// a1 has a prediction, one mode at (3, 1): ADE = FDE = 1 m.
Deployment GoldenLog() {
  Deployment d;
  d.scene = "golden";
  d.dt_s = 1.0;
  d.reward = {"tpp",
              {{"w_collision", 10},
               {"w_lane", 1},
               {"w_progress", 0.3},
               {"w_control", 0.05},
               {"collision_sharpness", std::log(3.0)}}};
  d.agents.push_back({"ego", "vehicle", {2, 2}, true, {{0, 0, 0, 0}, {0, 0, 0, 0}}, {1, 1}});
  d.agents.push_back({"a1", "vehicle", {2, 2}, false, {{3, 0, 0, 0}, {3, 0, 0, 0}}, {1, 1}});
  d.agents.push_back({"a2", "vehicle", {2, 2}, false, {{1, 4, 0, 0}, {1, 4, 0, 0}}, {1, 1}});
  Replan r;
  r.step = 0;
  r.num_candidates = 2;
  r.horizon = 1;
  r.candidates = {{0, 0, 0, 0}, {-4, 0, 0, 1}};
  r.executed = 0;
  r.predictions.push_back({1, 1, 1, {1.0}, {{3, 1}}});
  d.replans.push_back(r);
  return d;
}

struct Golden {
  double a1 = 10 * (0.25 - 1.0 / 244), a2 = 10 * (0.1 - 1.0 / 28);
  double progress = 0.3 * (2 / std::numbers::pi) * std::atan(2.0), control = -0.05;
  double rm = a1 + a2 + progress + control;
};

TEST(Attribution, GoldenLogByHand) {
  const Deployment d = GoldenLog();
  const auto reward = CreateSceneReward(d);
  const LaneLocator lanes(d.map);
  const Golden g;
  for (RewardPrecision p : {RewardPrecision::kReference, RewardPrecision::kFloat32}) {
    const ReplanAttribution a = ExplainReplan(d, 0, *reward, lanes, {1.0, p});
    EXPECT_EQ(a.regret.best, 1);
    EXPECT_EQ(a.regret.executed, 0);
    EXPECT_NEAR(a.rm_from_terms, g.rm, 1e-12);
    EXPECT_NEAR(a.regret.rm, g.rm, p == RewardPrecision::kReference ? 1e-12 : 1e-5);
    EXPECT_NEAR(a.regret.grm, std::tanh(g.rm / 2), p == RewardPrecision::kReference ? 1e-12 : 1e-5);
    EXPECT_DOUBLE_EQ(a.lane_term, 0.0);
    EXPECT_NEAR(a.progress_term, g.progress, 1e-15);
    EXPECT_NEAR(a.control_term, g.control, 1e-15);
    ASSERT_EQ(a.agents.size(), 2u);
    EXPECT_EQ(a.agents[0].agent, 1);  // sorted by share: a1 first
    EXPECT_EQ(a.agents[1].agent, 2);
    EXPECT_NEAR(a.agents[0].rm_term, g.a1, 1e-14);
    EXPECT_NEAR(a.agents[1].rm_term, g.a2, 1e-14);
    EXPECT_NEAR(a.agents[0].share, g.a1 / g.rm, 1e-14);
    EXPECT_NEAR(a.agents[1].share, g.a2 / g.rm, 1e-14);
    const double tol = p == RewardPrecision::kReference ? 1e-12 : 1e-5;
    EXPECT_NEAR(a.agents[0].grm_without, std::tanh((g.rm - g.a1) / 2), tol);
    EXPECT_NEAR(a.agents[1].grm_without, std::tanh((g.rm - g.a2) / 2), tol);
    // p_exec = 1 / (1 + e^{Δr}).
    EXPECT_NEAR(a.agents[0].p_exec_without, 1 / (1 + std::exp(g.rm - g.a1)), tol);
    ASSERT_TRUE(a.agents[0].ade_m && a.agents[0].fde_m);
    EXPECT_DOUBLE_EQ(*a.agents[0].ade_m, 1.0);
    EXPECT_DOUBLE_EQ(*a.agents[0].fde_m, 1.0);
    EXPECT_FALSE(a.agents[1].ade_m.has_value());  // no prediction of a2
    EXPECT_EQ(a.top_agent, 1);
    EXPECT_NEAR(a.top_share, g.a1 / g.rm, 1e-14);
    EXPECT_EQ(a.grm_agent, 1);
    EXPECT_NEAR(a.grm_delta, std::tanh(g.rm / 2) - std::tanh((g.rm - g.a1) / 2), tol);
  }
}

TEST(Attribution, ExecutedIsBestHasNoShares) {
  Deployment d = GoldenLog();
  d.replans[0].executed = 1;
  const auto reward = CreateSceneReward(d);
  const ReplanAttribution a = ExplainReplan(d, 0, *reward, LaneLocator(d.map), {});
  EXPECT_EQ(a.regret.rm, 0.0);
  EXPECT_EQ(a.rm_from_terms, 0.0);
  EXPECT_EQ(a.top_agent, -1);
  EXPECT_TRUE(std::isnan(a.top_share));
  for (const auto& agent : a.agents) EXPECT_TRUE(std::isnan(agent.share));
  // Without either agent candidate 1 is still the best (r_1 − r_0 = 0.80
  // without a1, 2.62 without a2), so GRM stays 0 and no agent moves it.
  EXPECT_EQ(a.grm_agent, -1);
  for (const auto& agent : a.agents) EXPECT_EQ(agent.grm_without, 0.0);
}

TEST(Attribution, ScoreStepsCarryTheTopContributor) {
  const Deployment d = GoldenLog();
  ScoreOptions o;
  o.keep_steps = true;
  o.precision = RewardPrecision::kReference;
  const SceneScores s = ScoreDeployment(d, o);
  const auto cols = StepColumns(o.metrics);
  ASSERT_GE(cols.size(), 2u);
  EXPECT_EQ(cols[cols.size() - 2], "top_agent");  // appended: earlier positions stay
  EXPECT_EQ(cols.back(), "top_share");
  EXPECT_EQ(cols[0], "grm");
  EXPECT_EQ(cols[1], "rm");
  ASSERT_EQ(s.step_values.size(), cols.size());
  const Golden g;
  EXPECT_NEAR(s.step_values[1], g.rm, 1e-12);  // score's RM: the terms' sum
  EXPECT_EQ(s.step_values[cols.size() - 2], 1.0);
  EXPECT_NEAR(s.step_values.back(), g.a1 / g.rm, 1e-14);
  // Without rm no top columns.
  EXPECT_THAT(StepColumns(MetricSet::Parse("grm,ade")),
              ::testing::Not(::testing::Contains("top_agent")));
}

// The additive split against the scorer on a busier scene: a lane, three
// agents, five candidates over H = 10: Σ terms = RM within 1e-12 relative
// at the reference precision, 1e-5 at float32, and the shares sum to 1.
TEST(Attribution, TermsSumToScoreRm) {
  Deployment d;
  d.scene = "busy";
  d.dt_s = 0.1;
  d.reward = {"tpp", {}};
  d.map.lanes.push_back({"l0", {{-10, 0}, {100, 0}}, 3.6, {}, {}, {}, {}});
  Agent ego{"ego", "vehicle", {4.5, 1.9}, true, {}, {}};
  for (int s = 0; s < 12; ++s) ego.rows.push_back({s * 1.0, 0, 0, 10}), ego.observed.push_back(1);
  d.agents.push_back(ego);
  const double lat[] = {0.0, 3.0, -2.5};
  for (int j = 0; j < 3; ++j) {
    Agent a{"h" + std::to_string(j), "vehicle", {4.5, 1.9}, false, {}, {}};
    for (int s = 0; s < 12; ++s)
      a.rows.push_back({8.0 + 3 * j + 0.3 * s, lat[j] - 0.1 * s * j, 0.05 * j, 3}),
          a.observed.push_back(1);
    d.agents.push_back(a);
  }
  Replan r;
  r.step = 1;
  r.num_candidates = 5;
  r.horizon = 10;
  for (int k = 0; k < 5; ++k)
    for (int h = 1; h <= 10; ++h)
      r.candidates.push_back({1.0 + (1.0 - 0.15 * k) * h, 0.3 * (k - 2) * h * 0.1, 0.03 * (k - 2),
                              10 - 1.5 * k * h * 0.1});
  for (int exec = 0; exec < 5; ++exec) {
    r.executed = exec;
    d.replans = {r};
    const auto reward = CreateSceneReward(d);
    const LaneLocator lanes(d.map);
    for (RewardPrecision p : {RewardPrecision::kReference, RewardPrecision::kFloat32}) {
      const ReplanAttribution a = ExplainReplan(d, 0, *reward, lanes, {1.0, p});
      double sum = a.lane_term + a.progress_term + a.control_term, shares = 0.0;
      for (const auto& agent : a.agents) sum += agent.rm_term;
      const double scale = std::max(1.0, std::abs(a.regret.r_best));
      EXPECT_NEAR(sum, a.rm_from_terms, 1e-12 * scale);
      EXPECT_NEAR(a.rm_from_terms, a.regret.rm,
                  (p == RewardPrecision::kReference ? 1e-12 : 1e-5) * scale)
          << exec;
      if (a.regret.rm > 0) {
        shares = (a.lane_term + a.progress_term + a.control_term) / a.rm_from_terms;
        for (const auto& agent : a.agents) shares += agent.share;
        EXPECT_NEAR(shares, 1.0, 1e-12);
      }
      // score --steps says the same top contributor.
      ScoreOptions o;
      o.keep_steps = true;
      o.precision = p;
      const SceneScores s = ScoreDeployment(d, o);
      const double top = s.step_values[StepColumns(o.metrics).size() - 2];
      if (a.top_agent < 0)
        EXPECT_TRUE(std::isnan(top));
      else
        EXPECT_EQ(top, a.top_agent);
    }
  }
}

TEST(Attribution, DefaultOptionsAreValid) { EXPECT_EQ(ExplainOptions{}.Validate(), ""); }

TEST(Attribution, ErrorLines) {
  const Deployment d = GoldenLog();
  const auto reward = CreateSceneReward(d);
  EXPECT_THAT([&] { ExplainReplan(d, 3, *reward, LaneLocator(d.map), {}); },
              ::testing::ThrowsMessage<InvalidInput>(HasSubstr("replan 3 out of range")));
  EXPECT_THAT([&] { ExplainReplan(d, 0, *reward, LaneLocator(d.map), {-1.0}); },
              ::testing::ThrowsMessage<InvalidInput>(HasSubstr("beta = -1")));
}

}  // namespace
}  // namespace hindsight
