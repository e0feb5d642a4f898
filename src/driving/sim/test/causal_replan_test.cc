#include "driving/sim/causal_replan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "driving/io/deployment_json.h"
#include "driving/prediction/registry.h"
#include "driving/sim/explain.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

SuiteOptions Suite(int scenes, double duration_s) {
  SuiteOptions o;
  o.scenes = scenes;
  o.duration_s = duration_s;
  o.seed = 11;
  return o;
}

// The re-plan with nothing replaced is the logged replan, bit for bit: the
// candidate set and the executed index, at every replan of a simulated
// scene of each of two templates, from the log after a JSON round trip (what
// `hindsight explain` reads), with the setup recovered from the log alone.
TEST(CausalReplan, NothingReplacedReproducesTheLog) {
  for (int index : {0, 1}) {
    const Scenario s = MakeScenario(Suite(2, 4.0), index);
    const auto idm = MakePredictorFactory("idm")();
    const SimulationResult run = SimulateScenario(s, *idm);
    const Deployment log = ParseDeploymentJson(WriteDeploymentJson(run.log), "test");
    const LogSimulation sim = RecoverSimulation(log);
    EXPECT_EQ(sim.predictor, "idm");
    EXPECT_EQ(sim.scenario.ego_route, s.ego_route);
    EXPECT_EQ(sim.scenario.duration_s, s.duration_s);
    ASSERT_GT(log.replans.size(), 3u);
    for (std::size_t t = 0; t < log.replans.size(); ++t) {
      const PlanResult again = ReplanFromLog(sim.scenario, log, t, *idm, sim.options);
      EXPECT_EQ(again.candidates, log.replans[t].candidates) << s.id << " replan " << t;
      EXPECT_EQ(again.executed, log.replans[t].executed) << s.id << " replan " << t;
    }
    const CausalExplanation c = ExplainCausally(sim, log, log.replans.size() - 1, *idm, {});
    EXPECT_TRUE(c.reproduced);
    for (const auto& a : c.agents) {
      EXPECT_LE(a.distance_m, 30.0);
      EXPECT_EQ(a.changed, a.executed != c.logged_executed);
      EXPECT_NEAR(a.rm_drop, c.rm - a.rm, 1e-15);
    }
  }
}

// The same with the ego's driving perturbed (ego noise: the rows are not the
// plans) and a replan period other than the default (read back from the
// provenance).
TEST(CausalReplan, ReproducesWithEgoNoiseAndAnotherReplanPeriod) {
  const Scenario s = MakeScenario(Suite(3, 3.0), 2);
  const auto idm = MakePredictorFactory("idm")();
  SimulationOptions o;
  o.ego_noise.scale = 1.0;
  o.replan_period_s = 0.3;
  const SimulationResult run = SimulateScenario(s, *idm, o);
  const LogSimulation sim = RecoverSimulation(run.log);
  EXPECT_EQ(sim.options.replan_period_s, 0.3);
  ASSERT_GT(run.log.replans.size(), 5u);
  for (std::size_t t = 0; t < run.log.replans.size(); ++t) {
    const PlanResult again = ReplanFromLog(sim.scenario, run.log, t, *idm, sim.options);
    EXPECT_EQ(again.candidates, run.log.replans[t].candidates) << t;
    EXPECT_EQ(again.executed, run.log.replans[t].executed) << t;
  }
}

// The correction itself: the corrected agent's every mode is its observed
// future, the others untouched.
TEST(CausalReplan, CorrectedPredictorReplacesOneAgent) {
  const Scenario s = MakeScenario(Suite(1, 3.0), 0);
  const auto cv = MakePredictorFactory("cv")();
  SceneSnapshot scene;
  scene.dt_s = 0.1;
  for (int i = 0; i < 2; ++i) {
    AgentTrack t;
    t.agent = i + 1;
    t.size = {4.5, 1.9};
    t.history = {State{10.0 * i, 0, 0, 5}};
    t.observed = {1};
    scene.humans.push_back(t);
  }
  scene.ego.history = {State{-10, 0, 0, 5}};
  scene.ego.observed = {1};
  EgoPlans plans{1, 3, {State{-9.5, 0, 0, 5}, State{-9, 0, 0, 5}, State{-8.5, 0, 0, 5}}};
  const Prediction base = cv->Predict(scene, plans);
  CorrectedPredictor::Correction c{2, {{1, 1}, {2, 2}, {3, 3}}, {1, 0, 1}};
  const Prediction p = CorrectedPredictor(*cv, {c}).Predict(scene, plans);
  EXPECT_EQ(p.at(0, 1, 0, 0), (Point2{1, 1}));
  EXPECT_EQ(p.at(0, 1, 0, 1), base.at(0, 1, 0, 1));  // unobserved row: the prediction's
  EXPECT_EQ(p.at(0, 1, 0, 2), (Point2{3, 3}));
  for (int h = 0; h < 3; ++h) EXPECT_EQ(p.at(0, 0, 0, h), base.at(0, 0, 0, h));
  EXPECT_EQ(p.probs, base.probs);
}

TEST(CausalReplan, DefaultOptionsAreValidAndBadOnesNamed) {
  EXPECT_EQ(CausalOptions{}.Validate(), "");
  EXPECT_EQ(SceneExplainOptions{}.Validate(), "");
  CausalOptions c;
  c.radius_m = 0;
  EXPECT_THAT(c.Validate(), HasSubstr("radius_m = 0"));
  SceneExplainOptions e;
  e.beta = -1;
  EXPECT_THAT(e.Validate(), HasSubstr("beta = -1"));
}

TEST(CausalReplan, LogsNotFromTheSimulatorAreRefused) {
  Deployment d;
  d.scene = "imported";
  EXPECT_THAT([&] { RecoverSimulation(d); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("scene \"imported\": not a log of hindsight simulate")));
}

}  // namespace
}  // namespace hindsight
