#include "driving/prediction/constant_velocity.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

AgentTrack Track(const std::string& id, std::vector<State> history) {
  AgentTrack t;
  t.id = id;
  t.size = BoxSize{4.5, 1.9};
  t.observed.assign(history.size(), 1);
  t.history = std::move(history);
  return t;
}

EgoPlans Plans(int num_plans, int horizon) {
  EgoPlans plans;
  plans.num_plans = num_plans;
  plans.horizon = horizon;
  for (int b = 0; b < num_plans; ++b) {
    for (int h = 0; h < horizon; ++h) plans.states.push_back(State{1.0 * h, 3.0 * b, 0, 10});
  }
  return plans;
}

TEST(ConstantVelocityPathTest, GoldenPositionsWorkedByHand) {
  // Heading 90°, 2 m/s, dt 0.5 s: each row moves 1 m up.
  Point2 rows[3];
  ConstantVelocityPath(State{1.0, 2.0, std::numbers::pi / 2, 2.0}, 0.5, 3, rows);
  EXPECT_NEAR(rows[0].x_m, 1.0, 1e-12);
  EXPECT_NEAR(rows[0].y_m, 3.0, 1e-12);
  EXPECT_NEAR(rows[1].y_m, 4.0, 1e-12);
  EXPECT_NEAR(rows[2].x_m, 1.0, 1e-12);
  EXPECT_NEAR(rows[2].y_m, 5.0, 1e-12);
}

TEST(ConstantVelocityPredictorTest, GoldenPositionsForEveryPlanAndHuman) {
  SceneSnapshot scene;
  scene.dt_s = 0.1;
  scene.step = 40;
  // a1: along +x at 10 m/s from (0, 0); a2: heading 3-4-5 triangle (cos 0.6,
  // sin 0.8) at 5 m/s from (10, -2), with an older history row that CV ignores.
  scene.humans.push_back(Track("a1", {State{0, 0, 0, 10}}));
  scene.humans.push_back(
      Track("a2", {State{0, 0, 1.0, 99}, State{10, -2, std::atan2(0.8, 0.6), 5}}));
  const ConstantVelocityPredictor cv;
  const Prediction p = cv.Predict(scene, Plans(3, 4));
  ValidatePrediction(p, 3, 2, 4, cv.name());
  ASSERT_EQ(p.num_modes, 1);
  for (int b = 0; b < 3; ++b) {
    for (int a = 0; a < 2; ++a) EXPECT_EQ(p.prob(b, a, 0), 1.0);
    // Row h is the position at step + h + 1: a1 moves 1 m per row.
    EXPECT_NEAR(p.at(b, 0, 0, 0).x_m, 1.0, 1e-12);
    EXPECT_NEAR(p.at(b, 0, 0, 3).x_m, 4.0, 1e-12);
    EXPECT_NEAR(p.at(b, 0, 0, 3).y_m, 0.0, 1e-12);
    // a2 moves 0.5 m per row: (0.3, 0.4) per row.
    EXPECT_NEAR(p.at(b, 1, 0, 0).x_m, 10.3, 1e-12);
    EXPECT_NEAR(p.at(b, 1, 0, 0).y_m, -1.6, 1e-12);
    EXPECT_NEAR(p.at(b, 1, 0, 3).x_m, 11.2, 1e-12);
    EXPECT_NEAR(p.at(b, 1, 0, 3).y_m, -0.4, 1e-12);
  }
}

TEST(ConstantVelocityPredictorTest, StoppedVehicleStaysPut) {
  SceneSnapshot scene;
  scene.humans.push_back(Track("truck", {State{50, 3.6, 0.3, 0.0}}));
  const Prediction p = ConstantVelocityPredictor().Predict(scene, Plans(2, 30));
  for (int h = 0; h < 30; ++h) {
    EXPECT_EQ(p.at(1, 0, 0, h).x_m, 50.0);
    EXPECT_EQ(p.at(1, 0, 0, h).y_m, 3.6);
  }
}

TEST(ConstantVelocityPredictorTest, NoHumansGivesAValidEmptyPrediction) {
  SceneSnapshot scene;
  const Prediction p = ConstantVelocityPredictor().Predict(scene, Plans(5, 30));
  EXPECT_EQ(p.num_plans, 5);
  EXPECT_EQ(p.num_humans, 0);
  EXPECT_EQ(p.num_modes, 1);
  EXPECT_EQ(p.horizon, 30);
  EXPECT_TRUE(p.positions.empty());
  ValidatePrediction(p, 5, 0, 30, "cv");
}

TEST(ConstantVelocityPredictorTest, RejectsBadInputsNamingThePredictor) {
  SceneSnapshot scene;
  EgoPlans plans = Plans(2, 3);
  plans.states.pop_back();
  EXPECT_THAT(ErrorOf([&] { ConstantVelocityPredictor().Predict(scene, plans); }),
              HasSubstr("cv: plans.states has 5 rows"));
}

}  // namespace
}  // namespace hindsight
