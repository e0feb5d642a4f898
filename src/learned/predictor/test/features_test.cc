#include "learned/predictor/features.h"

#include <gtest/gtest.h>

#include <cmath>

#include "driving/map/lane_geometry.h"

namespace hindsight::learned {
namespace {

AgentTrack Straight(int rows, double x0, double y0, double speed, double dt = 0.1) {
  AgentTrack t;
  t.size = {4.5, 2.0};
  for (int r = 0; r < rows; ++r) {
    t.history.push_back({x0 + speed * dt * r, y0, 0.0, speed});
    t.observed.push_back(1);
  }
  return t;
}

RoadMap OneLane() {
  RoadMap map;
  Lane lane;
  lane.id = "l0";
  lane.width_m = 3.6;
  lane.centerline = {{-100.0, 0.0}, {300.0, 0.0}};
  map.lanes.push_back(lane);
  return map;
}

TEST(FrameTest, RoundTripAndHandWorkedPoint) {
  const Frame f{1.0, 2.0, M_PI / 2};
  const Point2 local = f.ToLocal({1.0, 3.0});  // 1 m ahead along +y
  EXPECT_NEAR(local.x_m, 1.0, 1e-12);
  EXPECT_NEAR(local.y_m, 0.0, 1e-12);
  const Point2 back = f.ToWorld({2.5, -0.5});
  const Point2 again = f.ToLocal(back);
  EXPECT_NEAR(again.x_m, 2.5, 1e-12);
  EXPECT_NEAR(again.y_m, -0.5, 1e-12);
  EXPECT_NEAR(back.x_m, 1.5, 1e-12);  // 0.5 m to the right of travel (+y) is +x
  EXPECT_NEAR(back.y_m, 4.5, 1e-12);
}

TEST(FeaturizeSceneTest, HistoryRowsAreInTheAgentFrameAndScaled) {
  SceneSnapshot s;
  s.ego = Straight(11, 0.0, 0.0, 10.0);
  s.humans.push_back(Straight(11, 20.0, 0.0, 10.0));
  const SceneFeatures f = FeaturizeScene(s);
  ASSERT_EQ(f.num_agents, 1);
  ASSERT_EQ(f.agents.size(), static_cast<std::size_t>(kAgentFeatures));
  // Now (last row): origin, aligned, 10 m/s -> 1.0, observed.
  const float* now = &f.agents[(kHistoryRows - 1) * kHistoryValues];
  EXPECT_FLOAT_EQ(now[0], 0.0f);
  EXPECT_FLOAT_EQ(now[1], 0.0f);
  EXPECT_FLOAT_EQ(now[2], 1.0f);
  EXPECT_FLOAT_EQ(now[3], 0.0f);
  EXPECT_FLOAT_EQ(now[4], 1.0f);
  EXPECT_FLOAT_EQ(now[5], 1.0f);
  // 1 s ago: 10 m behind -> x = -1.0.
  EXPECT_NEAR(f.agents[0], -1.0f, 1e-6);
  // Size.
  EXPECT_FLOAT_EQ(f.agents[kHistoryRows * kHistoryValues], 0.9f);
  EXPECT_FLOAT_EQ(f.agents[kHistoryRows * kHistoryValues + 1], 0.4f);
  // Pose in the ego frame: 20 m ahead of the ego (which moved 10 m): x = 20/50.
  EXPECT_NEAR(f.poses[0], 20.0f / 50.0f, 1e-6);
  EXPECT_NEAR(f.poses[1], 0.0f, 1e-6);
  EXPECT_NEAR(f.poses[2], 1.0f, 1e-6);
  // No map: every map value zero.
  for (int i = 0; i < kMapScalars + 2 * kLanePoints; ++i)
    EXPECT_EQ(f.agents[kHistoryRows * kHistoryValues + 2 + i], 0.0f) << i;
}

TEST(FeaturizeSceneTest, ShortHistoryIsPaddedAtTheFrontAsUnobserved) {
  SceneSnapshot s;
  s.ego = Straight(1, 0.0, 0.0, 5.0);
  AgentTrack h = Straight(3, 10.0, 0.0, 5.0);
  h.observed[1] = 0;  // a gap
  s.humans.push_back(h);
  const SceneFeatures f = FeaturizeScene(s);
  for (int r = 0; r < kHistoryRows - 3; ++r)
    for (int v = 0; v < kHistoryValues; ++v) EXPECT_EQ(f.agents[r * kHistoryValues + v], 0.0f);
  EXPECT_EQ(f.agents[(kHistoryRows - 3) * kHistoryValues + 5], 1.0f);
  EXPECT_EQ(f.agents[(kHistoryRows - 2) * kHistoryValues + 5], 0.0f);  // the gap
  EXPECT_EQ(f.agents[(kHistoryRows - 1) * kHistoryValues + 5], 1.0f);
  // The ego's own history has one observed row (now).
  EXPECT_EQ(f.ego_history[(kHistoryRows - 1) * kHistoryValues + 5], 1.0f);
  EXPECT_EQ(f.ego_history[(kHistoryRows - 2) * kHistoryValues + 5], 0.0f);
}

TEST(FeaturizeSceneTest, MapFeaturesOfAStraightLane) {
  const LaneNetwork lanes(OneLane());
  SceneSnapshot s;
  s.lanes = &lanes;
  s.ego = Straight(11, 0.0, 0.0, 10.0);
  s.humans.push_back(Straight(11, 30.0, 1.0, 10.0));  // 1 m left of the centre
  const SceneFeatures f = FeaturizeScene(s);
  const float* m = &f.agents[kHistoryRows * kHistoryValues + 2];
  EXPECT_EQ(m[0], 1.0f);          // on a lane
  EXPECT_NEAR(m[1], 0.5f, 1e-6);  // lateral 1 m / 2
  EXPECT_NEAR(m[2], 0.0f, 1e-6);  // aligned
  EXPECT_NEAR(m[3], 1.0f, 1e-6);
  EXPECT_NEAR(m[4], 0.9f, 1e-6);  // 3.6 / 4
  EXPECT_EQ(m[5], 0.0f);          // no neighbours
  EXPECT_EQ(m[6], 0.0f);
  EXPECT_EQ(m[7], 0.0f);                   // no speed limit
  EXPECT_NEAR(m[8], 1.0f, 1e-6);           // 260 m of lane ahead, clamped
  for (int j = 0; j < kLanePoints; ++j) {  // centre 1 m to the right, every 8 m
    EXPECT_NEAR(m[kMapScalars + 2 * j], kLaneSpacing_m * j / 20.0, 1e-5) << j;
    EXPECT_NEAR(m[kMapScalars + 2 * j + 1], -1.0 / 20.0, 1e-5) << j;
  }
}

TEST(FeaturizePlansTest, RowsInTheEgoFrame) {
  EgoPlans plans;
  plans.num_plans = 2;
  plans.horizon = 1;
  plans.states = {{10.0, 0.0, 0.0, 5.0}, {0.0, 20.0, M_PI / 2, 0.0}};
  const State ego{0.0, 0.0, 0.0, 5.0};
  const std::vector<float> f = FeaturizePlans(ego, plans);
  ASSERT_EQ(f.size(), 2u * kPlanValues);
  EXPECT_NEAR(f[0], 1.0f, 1e-6);
  EXPECT_NEAR(f[1], 0.0f, 1e-6);
  EXPECT_NEAR(f[2], 1.0f, 1e-6);
  EXPECT_NEAR(f[3], 0.0f, 1e-6);
  EXPECT_NEAR(f[4], 0.5f, 1e-6);
  EXPECT_NEAR(f[5], 0.0f, 1e-6);
  EXPECT_NEAR(f[6], 2.0f, 1e-6);
  EXPECT_NEAR(f[7], 0.0f, 1e-6);
  EXPECT_NEAR(f[8], 1.0f, 1e-6);
}

}  // namespace
}  // namespace hindsight::learned
