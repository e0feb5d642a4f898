// The conformance suite every Predictor passes (driving/prediction/predictor.h):
// shapes and probabilities, the empty scene, batch independence,
// determinism across calls and instances, ego conditioning where the
// predictor claims it, and the shared input checks. A test program includes
// this header once and instantiates the suite with its own predictors:
//
//   INSTANTIATE_TEST_SUITE_P(Builtin, PredictorConformanceTest,
//                            ::testing::Values(PredictorCase{"cv", ...}),
//                            PredictorCaseName);
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/map/lane_geometry.h"
#include "driving/prediction/predictor.h"
#include "driving/prediction/test/driving_track.h"

namespace hindsight::testing {

/// One predictor under test.
struct PredictorCase {
  std::string name;  ///< a test-name-safe label
  PredictorFactory factory;
  /// Whether some human's prediction must depend on the ego's plan (a
  /// follower behind the ego in its lane, in the scene below).
  bool ego_conditioned = false;
  /// Largest difference allowed between a plan predicted alone and in a
  /// batch (0: the same bits; a network's batched kernels may round apart).
  double batch_tolerance = 0.0;
  /// The one horizon a model predicts (a trained network's), 0 for any: the
  /// suite uses it wherever it would choose one, and checks that another
  /// horizon is refused with InvalidInput.
  int fixed_horizon = 0;
};

inline std::string PredictorCaseName(const ::testing::TestParamInfo<PredictorCase>& info) {
  return info.param.name;
}
inline void PrintTo(const PredictorCase& c, std::ostream* os) { *os << c.name; }

/// The scene of the suite: a straight two-lane road along +x (lanes at y = 0
/// and 3.6, 600 m, 10 m/s limit), the ego at x = 100 in the right lane at
/// 8 m/s; humans: a follower 12 m behind the ego in its lane, a leader 25 m
/// ahead, one in the left lane beside it, one with a gap in its history.
struct ConformanceScene {
  RoadMap map;
  LaneNetwork lanes;
  SceneSnapshot scene;

  ConformanceScene() : map(Road()), lanes(map) {
    scene.dt_s = 0.1;
    scene.step = 30;
    scene.lanes = &lanes;
    scene.ego = Track(-1, "ego", 100.0, 0.0, 8.0);
    scene.humans.push_back(Track(1, "follower", 88.0, 0.0, 9.0));
    scene.humans.push_back(Track(2, "leader", 125.0, 0.0, 7.0));
    scene.humans.push_back(Track(3, "left", 102.0, 3.6, 9.5));
    AgentTrack gappy = Track(4, "gappy", 60.0, 3.6, 10.0);
    gappy.observed[3] = gappy.observed[4] = 0;
    scene.humans.push_back(gappy);
  }

  /// B plans of the ego along its lane with constant accelerations from
  /// -3 to +1.5 m/s² (speed clamped at 0), H rows at dt.
  EgoPlans Plans(int num_plans, int horizon) const {
    EgoPlans plans;
    plans.num_plans = num_plans;
    plans.horizon = horizon;
    for (int b = 0; b < num_plans; ++b) {
      const double accel = num_plans == 1 ? 0.0 : -3.0 + 4.5 * b / (num_plans - 1);
      State s = scene.ego.history.back();
      for (int h = 0; h < horizon; ++h) {
        const double v = std::max(0.0, s.speed_mps + accel * scene.dt_s);
        s.x_m += 0.5 * (s.speed_mps + v) * scene.dt_s;
        s.speed_mps = v;
        plans.states.push_back(s);
      }
    }
    return plans;
  }

 private:
  static RoadMap Road() {
    RoadMap map;
    for (int i = 0; i < 2; ++i) {
      Lane l;
      l.id = i == 0 ? "l0" : "l1";
      l.centerline = {{0.0, 3.6 * i}, {300.0, 3.6 * i}, {600.0, 3.6 * i}};
      l.width_m = 3.6;
      if (i == 0) l.left = "l1";
      if (i == 1) l.right = "l0";
      l.speed_limit_mps = 10.0;
      map.lanes.push_back(l);
    }
    return map;
  }
  // An agent driving along +x at constant speed for 2 s up to now.
  static AgentTrack Track(int agent, const std::string& id, double x_m, double y_m,
                          double speed_mps) {
    return DrivingTrack(id, x_m, y_m, speed_mps, 21, agent);
  }
};

class PredictorConformanceTest : public ::testing::TestWithParam<PredictorCase> {
 protected:
  std::unique_ptr<Predictor> Make() const { return GetParam().factory(); }
  // `wanted`, or the model's one horizon.
  int H(int wanted) const {
    return GetParam().fixed_horizon > 0 ? GetParam().fixed_horizon : wanted;
  }
  ConformanceScene s_;
};

// Largest |difference| between plan `b` of `batch` and plan 0 of `single`.
inline double PlanDifference(const Prediction& batch, int b, const Prediction& single) {
  double worst = 0.0;
  for (int a = 0; a < batch.num_humans; ++a) {
    for (int k = 0; k < batch.num_modes; ++k) {
      worst = std::max(worst, std::abs(batch.prob(b, a, k) - single.prob(0, a, k)));
      for (int h = 0; h < batch.horizon; ++h) {
        worst = std::max(worst, std::abs(batch.at(b, a, k, h).x_m - single.at(0, a, k, h).x_m));
        worst = std::max(worst, std::abs(batch.at(b, a, k, h).y_m - single.at(0, a, k, h).y_m));
      }
    }
  }
  return worst;
}

TEST_P(PredictorConformanceTest, ShapesAndProbabilitiesAreThoseOfTheContract) {
  const auto predictor = Make();
  EXPECT_FALSE(predictor->name().empty());
  for (const auto& [plans, wanted] : {std::pair{1, 1}, std::pair{5, 30}, std::pair{3, 12}}) {
    const int horizon = H(wanted);
    const Prediction p = predictor->Predict(s_.scene, s_.Plans(plans, horizon));
    EXPECT_EQ(p.num_plans, plans);
    EXPECT_EQ(p.num_humans, static_cast<int>(s_.scene.humans.size()));
    EXPECT_EQ(p.horizon, horizon);
    EXPECT_GE(p.num_modes, 1);
    // Finite, probabilities >= 0 summing to 1 per (plan, human), joint modes.
    EXPECT_NO_THROW(ValidatePrediction(p, plans, p.num_humans, horizon, GetParam().name))
        << plans << " plans, H = " << horizon;
  }
}

TEST_P(PredictorConformanceTest, ASceneWithoutHumansGivesAnEmptyPredictionOfItsShape) {
  SceneSnapshot empty = s_.scene;
  empty.humans.clear();
  const Prediction p = Make()->Predict(empty, s_.Plans(4, H(20)));
  EXPECT_EQ(p.num_plans, 4);
  EXPECT_EQ(p.num_humans, 0);
  EXPECT_EQ(p.horizon, H(20));
  EXPECT_TRUE(p.positions.empty());
}

TEST_P(PredictorConformanceTest, EachPlanIsPredictedAsIfAlone) {
  const auto predictor = Make();
  const int B = 5, steps = H(30);
  const EgoPlans all = s_.Plans(B, steps);
  const Prediction batch = predictor->Predict(s_.scene, all);
  for (int b = 0; b < B; ++b) {
    EgoPlans one;
    one.num_plans = 1;
    one.horizon = steps;
    one.states.assign(all.states.begin() + b * steps, all.states.begin() + (b + 1) * steps);
    const Prediction single = predictor->Predict(s_.scene, one);
    ASSERT_EQ(single.num_modes, batch.num_modes);
    EXPECT_LE(PlanDifference(batch, b, single), GetParam().batch_tolerance) << "plan " << b;
  }
}

TEST_P(PredictorConformanceTest, IsDeterministicAcrossCallsAndInstances) {
  const EgoPlans plans = s_.Plans(4, H(25));
  const auto first = Make(), second = Make();
  const Prediction a = first->Predict(s_.scene, plans);
  const Prediction b = first->Predict(s_.scene, plans);
  const Prediction c = second->Predict(s_.scene, plans);
  EXPECT_EQ(a.probs, b.probs);
  EXPECT_EQ(a.probs, c.probs);
  ASSERT_EQ(a.positions.size(), c.positions.size());
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    ASSERT_EQ(a.positions[i].x_m, b.positions[i].x_m) << i;
    ASSERT_EQ(a.positions[i].y_m, c.positions[i].y_m) << i;
  }
}

TEST_P(PredictorConformanceTest, TheEgoPlanChangesThePredictionExactlyWhenConditioned) {
  // The ego braking hard vs speeding up: the follower behind it sees a
  // different leader.
  const Prediction p = Make()->Predict(s_.scene, s_.Plans(2, H(30)));
  double moved = 0.0;
  for (int a = 0; a < p.num_humans; ++a)
    for (int k = 0; k < p.num_modes; ++k)
      for (int h = 0; h < p.horizon; ++h)
        moved = std::max(moved, std::abs(p.at(0, a, k, h).x_m - p.at(1, a, k, h).x_m) +
                                    std::abs(p.at(0, a, k, h).y_m - p.at(1, a, k, h).y_m));
  if (GetParam().ego_conditioned) {
    EXPECT_GT(moved, 1e-3) << "an ego-conditioned predictor ignored the ego's plan";
  } else {
    EXPECT_EQ(moved, 0.0) << "a predictor that is not ego-conditioned depends on the plan";
  }
}

TEST_P(PredictorConformanceTest, BadInputsAreRefusedByTheSharedChecks) {
  const auto predictor = Make();
  const int steps = H(10);
  EgoPlans plans = s_.Plans(2, steps);
  plans.states.pop_back();  // one row short of 2 x H
  EXPECT_THROW(predictor->Predict(s_.scene, plans), InvalidInput);
  plans = s_.Plans(2, steps);
  plans.states[3].x_m = std::nan("");
  EXPECT_THROW(predictor->Predict(s_.scene, plans), InvalidInput);
  SceneSnapshot broken = s_.scene;
  broken.humans[1].history.clear();
  EXPECT_THROW(predictor->Predict(broken, s_.Plans(2, steps)), InvalidInput);
  broken = s_.scene;
  broken.dt_s = 0.0;
  EXPECT_THROW(predictor->Predict(broken, s_.Plans(2, steps)), InvalidInput);
  if (GetParam().fixed_horizon > 0) {
    EXPECT_THROW(predictor->Predict(s_.scene, s_.Plans(2, GetParam().fixed_horizon + 5)),
                 InvalidInput);
  }
}

}  // namespace hindsight::testing
