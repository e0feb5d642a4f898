#include "driving/sim/closed_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/prediction/registry.h"
#include "driving/scoring/scorer.h"
#include "driving/sim/suite_runner.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

SuiteOptions ShortSuite(int scenes, double duration_s = 3.0) {
  SuiteOptions o;
  o.scenes = scenes;
  o.duration_s = duration_s;
  o.seed = 11;
  return o;
}

double Measure(const Deployment& d, const std::string& name) {
  for (const auto& [k, v] : d.closed_loop)
    if (k == name) return v;
  return std::nan("");
}

TEST(ClosedLoopMeasuresTest, CountsOverlapFramesAndTheirCollisionCost) {
  ClosedLoopMeasures m(4.0);
  const LaneLocator no_lanes;
  const BoxSize unit{2.0, 2.0};
  // Apart by 1 m: no collision, separation 1.
  m.AddFrame(State{0, 0, 0, 0}, unit, {State{3, 0, 0, 0}}, {unit}, no_lanes);
  // Overlapping by 0.5 m (centres 1.5 m apart): one frame, cost σ(4·0.5) = 1/(1+e^-2).
  m.AddFrame(State{0, 0, 0, 0}, unit, {State{1.5, 0, 0, 0}}, {unit}, no_lanes);
  EXPECT_EQ(m.frames_in_collision(), 1);
  EXPECT_NEAR(m.total_collision_cost(), 1.0 / (1.0 + std::exp(-2.0)), 1e-12);
  EXPECT_NEAR(m.collision_severity(), 1.0 / (1.0 + std::exp(-2.0)), 1e-12);
  EXPECT_NEAR(m.min_separation_m(), -0.5, 1e-12);
  EXPECT_EQ(m.off_road_frames(), 0);  // no lanes: never off road
  EXPECT_DOUBLE_EQ(m.progress_m(), 0.0);
}

TEST(ClosedLoopMeasuresTest, OffRoadAndProgress) {
  RoadMap map;
  map.lanes.push_back(Lane{"l0", {{0, 0}, {100, 0}}, 3.6, std::nullopt, std::nullopt, {}, 10.0});
  const LaneLocator lanes(map);
  ClosedLoopMeasures m;
  m.AddFrame(State{0, 0, 0, 1}, {4.5, 1.9}, {}, {}, lanes);
  m.AddFrame(State{3, 4, 0, 1}, {4.5, 1.9}, {}, {}, lanes);  // 4 m off the centreline
  EXPECT_EQ(m.off_road_frames(), 1);
  EXPECT_DOUBLE_EQ(m.progress_m(), 5.0);
  EXPECT_EQ(m.collision_severity(), 0.0);
  // Nobody else: no min_separation_m in the list.
  for (const auto& [name, value] : m.ToList()) EXPECT_NE(name, "min_separation_m");
}

TEST(SimulationOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_EQ(SimulationOptions{}.Validate(), "");
  SimulationOptions o;
  o.replan_period_s = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("replan_period_s = 0"));
  o = {};
  o.predicted_reward_samples = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("predicted_reward_samples"));
  o = {};
  o.replan_period_s = 0.25;  // not a multiple of dt = 0.1
  const Scenario s = MakeScenario(ShortSuite(1), 0);
  const auto cv = MakePredictorFactory("cv")();
  try {
    SimulateScenario(s, *cv, o);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("whole multiple"));
  }
}

TEST(ClosedLoopTest, LogsEveryReplanInTheDeploymentFormat) {
  const Scenario s = MakeScenario(ShortSuite(1, 3.0), 0);
  const auto idm = MakePredictorFactory("idm")();
  const SimulationResult r = SimulateScenario(s, *idm);
  const Deployment& d = r.log;
  EXPECT_NO_THROW(ValidateDeployment(d, "test"));
  EXPECT_EQ(d.scene, s.id);
  EXPECT_EQ(d.agents.size(), s.humans.size() + 1);
  EXPECT_TRUE(d.agents[0].is_ego);
  EXPECT_EQ(d.agents[0].rows.size(), 61u);  // 3 s at 0.1 s, both ends, + the 3 s horizon
  ASSERT_EQ(d.replans.size(), 6u);          // every 0.5 s: steps 0, 5, ..., 25
  for (std::size_t i = 0; i < d.replans.size(); ++i) {
    const Replan& rp = d.replans[i];
    EXPECT_EQ(rp.step, static_cast<std::int64_t>(5 * i));
    EXPECT_LE(rp.num_candidates, 100);
    EXPECT_GE(rp.num_candidates, 2);
    EXPECT_EQ(rp.horizon, 30);
    EXPECT_EQ(rp.predictions.size(), s.humans.size());
    ASSERT_TRUE(rp.predicted_rewards.has_value());
    EXPECT_EQ(rp.predicted_rewards->size(), 20u);
    // The ego executes its plan: the next rows are the executed candidate's.
    ASSERT_LE(rp.step + rp.horizon, 60);  // every logged horizon fully observed
    for (int h = 1; h <= 5; ++h) {
      const State& row = d.agents[0].rows[rp.step + h];
      const State& planned = rp.candidate(rp.executed, h - 1);
      EXPECT_EQ(row.x_m, planned.x_m);
      EXPECT_EQ(row.y_m, planned.y_m);
    }
  }
  EXPECT_FALSE(d.closed_loop.empty());
  EXPECT_FALSE(std::isnan(Measure(d, "progress_m")));
  EXPECT_GT(Measure(d, "progress_m"), 5.0);  // it drives
  EXPECT_EQ(d.reward.name, "tpp");
}

TEST(ClosedLoopTest, ReplaysBitForBitFromTheSeed) {
  const auto idm = MakePredictorFactory("idm")();
  for (int index : {0, 1, 2}) {
    const SimulationResult a = SimulateScenario(MakeScenario(ShortSuite(3, 2.0), index), *idm);
    const SimulationResult b = SimulateScenario(MakeScenario(ShortSuite(3, 2.0), index), *idm);
    EXPECT_TRUE(a.log == b.log) << "scene " << index;
  }
}

std::string Provenance(const Deployment& d, const std::string& key) {
  for (const auto& [k, v] : d.provenance)
    if (k == key) return v;
  return "<absent>";
}

// Traffic replicates: the same scene with re-drawn drivers replays bit for
// bit, says which replicate it is, and drives differently.
TEST(ClosedLoopTest, TrafficReplicatesReplayAndDiffer) {
  const auto cv = MakePredictorFactory("cv")();
  for (int index : {0, 4}) {  // stopped_truck, merge
    SuiteOptions o = ShortSuite(6, 2.0);
    const Deployment base = SimulateScenario(MakeScenario(o, index), *cv).log;
    EXPECT_EQ(Provenance(base, "replicate"), "<absent>");  // default logs are as before
    o.replicate = 1;
    const Deployment r1 = SimulateScenario(MakeScenario(o, index), *cv).log;
    const Deployment r1_again = SimulateScenario(MakeScenario(o, index), *cv).log;
    EXPECT_TRUE(r1 == r1_again) << "scene " << index;
    EXPECT_EQ(Provenance(r1, "replicate"), "1");
    o.replicate = 2;
    const Deployment r2 = SimulateScenario(MakeScenario(o, index), *cv).log;
    EXPECT_EQ(Provenance(r2, "replicate"), "2");
    for (const Deployment* r : {&r1, &r2}) {
      EXPECT_EQ(r->scene, base.scene);
      EXPECT_EQ(r->seed, base.seed);
      ASSERT_EQ(r->agents.size(), base.agents.size());
    }
    // Same start, different closed-loop trajectories of the humans.
    bool differ_1 = false, differ_2 = false;
    for (std::size_t a = 1; a < base.agents.size(); ++a) {
      EXPECT_EQ(r1.agents[a].rows.front(), base.agents[a].rows.front());
      EXPECT_EQ(r2.agents[a].rows.front(), base.agents[a].rows.front());
      differ_1 = differ_1 || r1.agents[a].rows != base.agents[a].rows;
      differ_2 = differ_2 || r2.agents[a].rows != r1.agents[a].rows;
    }
    EXPECT_TRUE(differ_1) << "scene " << index;
    EXPECT_TRUE(differ_2) << "scene " << index;
  }
}

// The closed-loop columns of `score --closed-loop` read the names the
// simulator stores.
TEST(ClosedLoopTest, ScoreReadsTheStoredClosedLoopMeasures) {
  const auto cv = MakePredictorFactory("cv")();
  const SimulationResult r = SimulateScenario(MakeScenario(ShortSuite(1, 2.0), 0), *cv);
  const ClosedLoopMeasures& m = r.measures;
  ASSERT_LT(m.min_separation_m(), 1e299);  // there is traffic
  EXPECT_EQ(
      ClosedLoopValues(r.log),
      (std::vector<double>{m.total_collision_cost(), static_cast<double>(m.frames_in_collision()),
                           m.collision_severity(), static_cast<double>(m.off_road_frames()),
                           m.progress_m(), m.min_separation_m()}));
}

TEST(ClosedLoopTest, SimulateThenScoreEndToEnd) {
  std::vector<Deployment> logs;
  const SuiteSummary summary = SimulateSuite(
      ShortSuite(6, 2.0), SimulationOptions{}, MakePredictorFactory("cv"), 2, nullptr,
      [&](SimulationResult&& r) { logs.push_back(std::move(r.log)); }, nullptr);
  EXPECT_EQ(summary.simulated, 6);
  ASSERT_EQ(logs.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(logs[i].scene, MakeScenario(ShortSuite(6, 2.0), i).id);
  for (const Deployment& d : logs) {
    const SceneScores s = ScoreDeployment(d, ScoreOptions{});
    const auto cols = SceneColumns(MetricSet{});
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (cols[c].rfind("grm", 0) == 0) {
        EXPECT_GE(s.values[c], 0.0) << d.scene << " " << cols[c];
        EXPECT_LE(s.values[c], 1.0) << d.scene << " " << cols[c];
      }
    }
  }
}

TEST(SuiteRunnerTest, SameScenesInTheSameOrderWhateverTheThreadsAndSkipsWhatItIsTold) {
  auto run = [](int threads, const std::function<bool(const std::string&)>& skip) {
    std::vector<Deployment> logs;
    SimulateSuite(
        ShortSuite(4, 1.0), SimulationOptions{}, MakePredictorFactory("cv"), threads, skip,
        [&](SimulationResult&& r) { logs.push_back(std::move(r.log)); }, nullptr);
    return logs;
  };
  const auto one = run(1, nullptr);
  const auto two = run(2, nullptr);
  ASSERT_EQ(one.size(), 4u);
  EXPECT_TRUE(one == two);
  const std::string skipped = one[1].scene;
  const auto rest = run(2, [&](const std::string& id) { return id == skipped; });
  ASSERT_EQ(rest.size(), 3u);
  EXPECT_EQ(rest[0].scene, one[0].scene);
  EXPECT_EQ(rest[1].scene, one[2].scene);
}

}  // namespace
}  // namespace hindsight
