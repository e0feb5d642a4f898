#include "learned/predictor/dataset.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace hindsight::learned {
namespace {

Agent Moving(const std::string& id, double x0, double speed_mps, int rows, int observed_rows) {
  Agent a;
  a.id = id;
  a.size = {4.5, 2.0};
  for (int r = 0; r < rows; ++r) {
    a.rows.push_back({x0 + speed_mps * 0.1 * r, 0.0, 0.0, speed_mps});
    a.observed.push_back(r < observed_rows ? 1 : 0);
  }
  return a;
}

// 6 s at 0.1 s: the ego at 10 m/s; "near" 10 m ahead (seen for rows 0..40),
// "mid" 20 m ahead, "far" 200 m ahead (outside the 80 m radius).
Deployment Log() {
  Deployment d;
  d.scene = "s";
  d.dt_s = 0.1;
  Lane lane;
  lane.id = "l0";
  lane.centerline = {{-100.0, 0.0}, {400.0, 0.0}};
  d.map.lanes.push_back(lane);
  Agent ego = Moving("ego", 0.0, 10.0, 60, 60);
  ego.is_ego = true;
  d.agents = {ego, Moving("mid", 20.0, 10.0, 60, 60), Moving("near", 10.0, 10.0, 60, 41),
              Moving("far", 200.0, 10.0, 60, 60)};
  return d;
}

TEST(BuildSamplesTest, SampleStepsHumansAndFutures) {
  const std::vector<Sample> samples = BuildSamples(Log(), DatasetOptions{});
  // t + 30 < 60 rows, every 5 steps: 0, 5, ..., 25.
  ASSERT_EQ(samples.size(), 6u);
  const Sample& s = samples[2];
  EXPECT_EQ(s.step, 10);
  ASSERT_EQ(s.snapshot.humans.size(), 2u);     // "far" is outside the radius
  EXPECT_EQ(s.snapshot.humans[0].id, "near");  // nearest first
  EXPECT_EQ(s.snapshot.humans[1].id, "mid");
  EXPECT_EQ(s.snapshot.humans[0].agent, 2);
  ASSERT_EQ(s.snapshot.humans[0].history.size(), 11u);  // rows 0..10
  EXPECT_DOUBLE_EQ(s.snapshot.humans[0].history.back().x_m, 20.0);
  ASSERT_EQ(s.ego_future.num_plans, 1);
  ASSERT_EQ(s.ego_future.horizon, 30);
  EXPECT_DOUBLE_EQ(s.ego_future.at(0, 0).x_m, 11.0);   // row 11
  EXPECT_DOUBLE_EQ(s.ego_future.at(0, 29).x_m, 40.0);  // row 40
  EXPECT_DOUBLE_EQ(s.futures[1][0].x_m, 31.0);
  EXPECT_EQ(s.snapshot.lanes, s.lanes.get());
  // At t = 20 "near" is seen up to row 40: future rows 21..40 observed, 41..50 not.
  const Sample& later = samples[4];
  int seen = 0;
  for (auto o : later.future_observed[0]) seen += o;
  EXPECT_EQ(seen, 20);
  // Short history at t = 0: one row.
  EXPECT_EQ(samples[0].snapshot.humans[0].history.size(), 1u);
}

TEST(BuildSamplesTest, CapsHumansAndSkipsStepsWithoutTheEgo) {
  DatasetOptions o;
  o.max_humans = 1;
  Deployment d = Log();
  d.agents[0].observed[33] = 0;  // ego unseen at row 33: samples whose window holds it go
  const std::vector<Sample> samples = BuildSamples(d, o);
  // Windows t..t+30 containing 33: t = 5..25 step 5 -> only t = 0 survives.
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].snapshot.humans.size(), 1u);
}

TEST(BuildSamplesTest, OptionsThatDoNotFitTheLogAreRejected) {
  DatasetOptions o;
  o.sample_period_s = 0.25;
  EXPECT_THROW(BuildSamples(Log(), o), InvalidInput);
  o = {};
  o.max_humans = 0;
  EXPECT_THROW(BuildSamples(Log(), o), InvalidInput);
  EXPECT_NE(o.Validate().find("max_humans = 0"), std::string::npos);
}

TEST(ValidationSplitTest, StableAndNearTheFraction) {
  int val = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::string id = "scene-" + std::to_string(i);
    EXPECT_EQ(InValidationSplit(id, 0.1), InValidationSplit(id, 0.1));
    val += InValidationSplit(id, 0.1);
  }
  EXPECT_GT(val, 150);  // 200 expected; binomial sd ~13
  EXPECT_LT(val, 250);
  EXPECT_FALSE(InValidationSplit("x", 0.0));
  EXPECT_TRUE(InValidationSplit("x", 1.0));
}

}  // namespace
}  // namespace hindsight::learned
