#include "driving/prediction/idm_rollout.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/test/error_of.h"
#include "driving/prediction/constant_velocity.h"
#include "driving/prediction/registry.h"
#include "driving/prediction/test/driving_track.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

constexpr double kLimit = 10.0;

// A straight two-lane road along +x: "l0" at y = 0 (right), "l1" at y = 3.6.
RoadMap TwoLaneRoad() {
  RoadMap map;
  for (int i = 0; i < 2; ++i) {
    Lane l;
    l.id = i == 0 ? "l0" : "l1";
    l.centerline = {{0.0, 3.6 * i}, {600.0, 3.6 * i}};
    l.width_m = 3.6;
    if (i == 0) l.left = "l1";
    if (i == 1) l.right = "l0";
    l.speed_limit_mps = kLimit;
    map.lanes.push_back(l);
  }
  return map;
}

// An agent driving along +x at constant speed for 1 s up to `now`.
AgentTrack Driving(const std::string& id, double x_m, double y_m, double speed_mps) {
  return testing::DrivingTrack(id, x_m, y_m, speed_mps, 11);
}

// Plan b: the ego from `ego` along +x with constant acceleration accel[b]
// (speed clamped at 0), H rows at dt 0.1.
EgoPlans ConstantAccelerationPlans(const State& ego, const std::vector<double>& accel,
                                   int horizon) {
  EgoPlans plans;
  plans.num_plans = static_cast<int>(accel.size());
  plans.horizon = horizon;
  for (double a : accel) {
    State s = ego;
    for (int h = 0; h < horizon; ++h) {
      const double v = std::max(0.0, s.speed_mps + a * 0.1);
      s.x_m += 0.5 * (s.speed_mps + v) * 0.1;
      s.speed_mps = v;
      plans.states.push_back(s);
    }
  }
  return plans;
}

struct Fixture {
  RoadMap map = TwoLaneRoad();
  LaneNetwork lanes{map};
  SceneSnapshot scene;
  Fixture() {
    scene.dt_s = 0.1;
    scene.step = 20;
    scene.lanes = &lanes;
  }
};

double FinalX(const Prediction& p, int b, int a, int k) { return p.at(b, a, k, p.horizon - 1).x_m; }

TEST(IdmRolloutOptionsTest, DefaultsAreValidAndAreTheThreeModes) {
  const IdmRolloutOptions o;
  EXPECT_EQ(o.Validate(), "");
  ASSERT_EQ(o.modes.size(), 3u);
  EXPECT_EQ(o.modes[0].name, "nominal");
  EXPECT_EQ(o.modes[0].probability, 0.6);
  EXPECT_EQ(o.modes[1].name, "cautious");
  EXPECT_EQ(o.modes[1].probability, 0.2);
  EXPECT_EQ(o.modes[1].time_gap_scale, 1.6);
  EXPECT_EQ(o.modes[1].max_accel_scale, 0.6);
  EXPECT_EQ(o.modes[1].critical_gap_add_s, 2.0);
  EXPECT_TRUE(o.modes[1].reacts_to_ego);
  EXPECT_EQ(o.modes[2].name, "inattentive");
  EXPECT_EQ(o.modes[2].probability, 0.2);
  EXPECT_FALSE(o.modes[2].reacts_to_ego);
  EXPECT_EQ(o.behavior, "source");
}

TEST(IdmRolloutOptionsTest, BadOptionsAreNamed) {
  auto why = [](auto change) {
    IdmRolloutOptions o;
    change(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.behavior = "nope"; }),
              HasSubstr("behavior = \"nope\": unknown"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes.clear(); }),
              HasSubstr("modes: must hold at least one mode"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) {
                o.modes[1].probability = -0.2;
                o.modes[2].probability = 0.6;
              }),
              HasSubstr("modes[1].probability = -0.2: must be finite and >= 0"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes[2].probability = 0.1; }),
              HasSubstr("modes: probabilities sum to 0.9"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes[1].name = "nominal"; }),
              HasSubstr("modes[1].name = \"nominal\": also the name of modes[0]"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes[0].name = ""; }),
              HasSubstr("modes[0].name: must not be empty"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes[1].time_gap_scale = 0; }),
              HasSubstr("modes[1].time_gap_scale = 0"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes[1].max_accel_scale = -1; }),
              HasSubstr("modes[1].max_accel_scale = -1"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.modes[1].critical_gap_add_s = std::nan(""); }),
              HasSubstr("modes[1].critical_gap_add_s = nan"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.fallback_speed_limit_mps = 0; }),
              HasSubstr("fallback_speed_limit_mps = 0"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.stationary_window_s = -1; }),
              HasSubstr("stationary_window_s = -1"));
  EXPECT_THAT(why([](IdmRolloutOptions& o) { o.traffic.lookahead_m = 0; }),
              HasSubstr("traffic.lookahead_m = 0"));
  IdmRolloutOptions bad;
  bad.modes[0].probability = 0.7;
  EXPECT_THAT(ErrorOf([&] { IdmRolloutPredictor p(bad); }),
              HasSubstr("idm options: modes: probabilities sum to 1.1"));
}

TEST(IdmRolloutPredictorTest, ShapesAndJointProbabilitiesAreValid) {
  Fixture f;
  f.scene.ego = Driving("ego", 100, 0, 8);
  f.scene.humans = {Driving("a", 60, 0, 9), Driving("b", 130, 3.6, 10), Driving("c", 20, 3.6, 7)};
  const IdmRolloutPredictor idm;
  const EgoPlans plans = ConstantAccelerationPlans(f.scene.ego.history.back(), {0, -3, 1}, 30);
  const Prediction p = idm.Predict(f.scene, plans);
  ValidatePrediction(p, 3, 3, 30, idm.name());
  ASSERT_EQ(p.num_modes, 3);
  for (int b = 0; b < 3; ++b) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(p.prob(b, a, 0), 0.6);
      EXPECT_EQ(p.prob(b, a, 1), 0.2);
      EXPECT_EQ(p.prob(b, a, 2), 0.2);
    }
  }
}

TEST(IdmRolloutPredictorTest, FollowerBrakesBehindABrakingPlanNotBehindAnAcceleratingOne) {
  Fixture f;
  f.scene.ego = Driving("ego", 60, 0, 10);
  f.scene.humans = {Driving("follower", 35, 0, 10), Driving("beside", 35, 3.6, 10)};
  const IdmRolloutPredictor idm;
  // Plan 0 brakes to a stop within 2 s; plan 1 accelerates at 2 m/s².
  const EgoPlans plans = ConstantAccelerationPlans(f.scene.ego.history.back(), {-5.0, 2.0}, 30);
  const Prediction p = idm.Predict(f.scene, plans);
  ValidatePrediction(p, 2, 2, 30, "idm");
  // One batch, two plans, different futures for the follower (mode 0 and 1).
  for (int k : {0, 1}) {
    const double braking = FinalX(p, 0, 0, k) - 35.0;
    const double accelerating = FinalX(p, 1, 0, k) - 35.0;
    EXPECT_LT(braking, accelerating - 5.0) << "mode " << k;
    // Behind the braking plan it stops behind the ego's rear (ego stops at
    // x = 60 + 10²/(2·5) = 70, rear at 67.75), far short of 3 s at 10 m/s.
    EXPECT_LT(FinalX(p, 0, 0, k), 67.75 - 2.25) << "mode " << k;
    EXPECT_LT(braking, 25.0) << "mode " << k;
  }
  // Behind the accelerating plan it keeps about its speed (nominal mode).
  EXPECT_GT(FinalX(p, 1, 0, 0) - 35.0, 0.9 * 10.0 * 3.0);
  // The car in the other lane does not care about the plan.
  EXPECT_EQ(FinalX(p, 0, 1, 0), FinalX(p, 1, 1, 0));
  // Inattentive drivers ignore the robot: the same future under every plan,
  // the one the follower would have with nobody ahead.
  for (int h = 0; h < 30; ++h) {
    EXPECT_EQ(p.at(0, 0, 2, h).x_m, p.at(1, 0, 2, h).x_m);
    EXPECT_EQ(p.at(0, 0, 2, h).x_m, p.at(0, 1, 2, h).x_m);
  }
}

TEST(IdmRolloutPredictorTest, CautiousModeKeepsMoreDistance) {
  Fixture f;
  f.scene.ego = Driving("ego", 50, 0, 6);
  f.scene.humans = {Driving("follower", 25, 0, 10)};
  const IdmRolloutPredictor idm;
  const Prediction p =
      idm.Predict(f.scene, ConstantAccelerationPlans(f.scene.ego.history.back(), {0.0}, 30));
  EXPECT_LT(FinalX(p, 0, 0, 1), FinalX(p, 0, 0, 0) - 0.5);
}

TEST(IdmRolloutPredictorTest, StoppedVehicleStaysPredictedStopped) {
  Fixture f;
  f.scene.ego = Driving("ego", 20, 0, 10);
  f.scene.humans = {Driving("parked", 120, 0, 0.0), Driving("queued", 200, 3.6, 0.0),
                    Driving("leader", 208, 3.6, 0.0)};
  const IdmRolloutPredictor idm;
  const Prediction p =
      idm.Predict(f.scene, ConstantAccelerationPlans(f.scene.ego.history.back(), {0, -2}, 30));
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < 3; ++k) {
      for (int h = 0; h < 30; ++h) {
        EXPECT_EQ(p.at(b, 0, k, h).x_m, 120.0);
        EXPECT_NEAR(p.at(b, 0, k, h).y_m, 0.0, 1e-9);
        // The stationary leader of the queue has nobody ahead: parked too;
        // the one queued behind it has no room to move.
        EXPECT_EQ(p.at(b, 2, k, h).x_m, 208.0);
        EXPECT_LT(p.at(b, 1, k, h).x_m, 202.0);
      }
    }
  }
}

TEST(IdmRolloutPredictorTest, StationaryBehindAMovingLeaderIsQueuedNotParked) {
  Fixture f;
  // A car that has stood for 1 s with the ego just ahead pulling away.
  f.scene.ego = Driving("ego", 60, 0, 3.0);
  f.scene.humans = {Driving("queued", 50, 0, 0.0)};
  IdmRolloutOptions options;
  const IdmRolloutPredictor idm(options);
  const Prediction p =
      idm.Predict(f.scene, ConstantAccelerationPlans(f.scene.ego.history.back(), {2.0}, 30));
  EXPECT_GT(FinalX(p, 0, 0, 0), 52.0);
  // With hold_stationary off even a lone stationary car follows the rules
  // and drives off (here: onto a free road).
  options.hold_stationary = false;
  f.scene.humans = {Driving("lone", 300, 0, 0.0)};
  const Prediction q = IdmRolloutPredictor(options).Predict(
      f.scene, ConstantAccelerationPlans(f.scene.ego.history.back(), {0.0}, 30));
  EXPECT_GT(FinalX(q, 0, 0, 0), 303.0);
}

TEST(IdmRolloutPredictorTest, StationaryCarNearAGiveWayLineWaitsItIsNotParked) {
  // "in" (0..100 m) flows into "out" (100..600 m). A car standing 10 m before
  // the end of "in" is waiting at the line: predicted to drive off the free
  // road. One standing 50 m before it, with nobody ahead, looks parked.
  RoadMap map;
  map.lanes.push_back(
      Lane{"in", {{0, 0}, {100, 0}}, 3.6, std::nullopt, std::nullopt, {"out"}, kLimit});
  map.lanes.push_back(
      Lane{"out", {{100, 0}, {600, 0}}, 3.6, std::nullopt, std::nullopt, {}, kLimit});
  const LaneNetwork lanes(map);
  SceneSnapshot scene;
  scene.dt_s = 0.1;
  scene.step = 20;
  scene.lanes = &lanes;
  scene.ego = Driving("ego", 5, 0, 0.0);
  const auto final_x = [&](double x_m, double zone_m) {
    scene.humans = {Driving("h", x_m, 0, 0.0)};
    IdmRolloutOptions options;
    options.stationary_waiting_zone_m = zone_m;
    const Prediction p = IdmRolloutPredictor(options).Predict(
        scene, ConstantAccelerationPlans(scene.ego.history.back(), {0.0}, 30));
    return FinalX(p, 0, 0, 0);
  };
  EXPECT_GT(final_x(90.0, 15.0), 92.0);  // waiting: released
  EXPECT_EQ(final_x(50.0, 15.0), 50.0);  // parked: held
  EXPECT_EQ(final_x(90.0, 0.0), 90.0);   // no waiting zone: held as well
  IdmRolloutOptions bad;
  bad.stationary_waiting_zone_m = -1.0;
  EXPECT_THAT(bad.Validate(), HasSubstr("stationary_waiting_zone_m"));
}

TEST(IdmRolloutPredictorTest, NominalModeIsTheClosedLoopTrafficStep) {
  // The rollout's convention: step h sees the ego where it is at
  // scene.step + h (history.back(), then plan rows 0 .. H − 2), as the
  // closed loop steps the traffic before moving the ego; row h is after
  // step h.
  Fixture f;
  f.scene.ego = Driving("ego", 60, 0, 10);
  f.scene.humans = {Driving("follower", 40, 0, 11), Driving("beside", 45, 3.6, 9)};
  const EgoPlans plans = ConstantAccelerationPlans(f.scene.ego.history.back(), {-4.0}, 20);
  const Prediction p = IdmRolloutPredictor().Predict(f.scene, plans);

  const BehaviorDistribution source = BehaviorDistribution::Named("source");
  std::vector<State> poses;
  std::vector<BoxSize> sizes;
  std::vector<DriverParams> params;
  for (const AgentTrack& t : f.scene.humans) {
    poses.push_back(t.history.back());
    sizes.push_back(t.size);
    params.push_back(source.Nominal(kLimit));
  }
  TrafficWorld world = TrafficWorld::FromPoses(&f.lanes, poses, sizes, params, nullptr);
  State ego = f.scene.ego.history.back();
  for (int h = 0; h < 20; ++h) {
    world.Step(EgoView{ego, f.scene.ego.size, true}, 0.1, (20 + h + 1) * 0.1);
    ego = plans.at(0, h);
    for (int a = 0; a < 2; ++a) {
      EXPECT_EQ(p.at(0, a, 0, h).x_m, world.Pose(a).x_m) << "row " << h;
      EXPECT_EQ(p.at(0, a, 0, h).y_m, world.Pose(a).y_m) << "row " << h;
    }
  }
}

TEST(IdmRolloutPredictorTest, HumanOffTheMapFallsBackToConstantVelocity) {
  Fixture f;
  f.scene.ego = Driving("ego", 60, 0, 10);
  AgentTrack off = Driving("off", 50, 40.0, 5.0);  // 40 m beside the road
  f.scene.humans = {Driving("on", 200, 0, 10), off};
  const EgoPlans plans = ConstantAccelerationPlans(f.scene.ego.history.back(), {0, -3}, 30);
  const Prediction p = IdmRolloutPredictor().Predict(f.scene, plans);
  ValidatePrediction(p, 2, 2, 30, "idm");
  Point2 cv[30];
  ConstantVelocityPath(off.history.back(), 0.1, 30, cv);
  for (int b = 0; b < 2; ++b) {
    for (int k = 0; k < 3; ++k) {
      for (int h = 0; h < 30; ++h) {
        EXPECT_EQ(p.at(b, 1, k, h).x_m, cv[h].x_m);
        EXPECT_EQ(p.at(b, 1, k, h).y_m, cv[h].y_m);
      }
    }
  }
  // The placed human is still rolled out (it moves along its lane).
  EXPECT_NEAR(p.at(0, 0, 0, 29).y_m, 0.0, 1e-9);
}

TEST(IdmRolloutPredictorTest, NoHumansGivesAValidEmptyPrediction) {
  Fixture f;
  f.scene.ego = Driving("ego", 60, 0, 10);
  const Prediction p = IdmRolloutPredictor().Predict(
      f.scene, ConstantAccelerationPlans(f.scene.ego.history.back(), {0, 1, 2}, 30));
  EXPECT_EQ(p.num_plans, 3);
  EXPECT_EQ(p.num_humans, 0);
  EXPECT_EQ(p.num_modes, 1);
  ValidatePrediction(p, 3, 0, 30, "idm");
}

TEST(IdmRolloutPredictorTest, RejectsInputsItCannotUse) {
  Fixture f;
  f.scene.ego = Driving("ego", 60, 0, 10);
  f.scene.humans = {Driving("a", 20, 0, 10)};
  const EgoPlans plans = ConstantAccelerationPlans(f.scene.ego.history.back(), {0}, 5);
  const IdmRolloutPredictor idm;
  SceneSnapshot no_map = f.scene;
  no_map.lanes = nullptr;
  EXPECT_THAT(ErrorOf([&] { idm.Predict(no_map, plans); }), HasSubstr("idm: scene.lanes is null"));
  SceneSnapshot no_ego = f.scene;
  no_ego.ego.history.clear();
  EXPECT_THAT(ErrorOf([&] { idm.Predict(no_ego, plans); }),
              HasSubstr("idm: scene.ego.history is empty"));
  EgoPlans bad = plans;
  bad.horizon = 4;
  EXPECT_THAT(ErrorOf([&] { idm.Predict(f.scene, bad); }), HasSubstr("idm: plans.states has"));
}

TEST(IdmRolloutPredictorTest, RegistryMakesIt) {
  const std::unique_ptr<Predictor> p = MakePredictorFactory("idm")();
  EXPECT_EQ(p->name(), "idm");
  EXPECT_NE(dynamic_cast<IdmRolloutPredictor*>(p.get()), nullptr);
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory("x"); }),
              HasSubstr("unknown predictor \"x\" (known: cv, idm"));
}

}  // namespace
}  // namespace hindsight
