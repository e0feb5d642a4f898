#include "driving/prediction/predictor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

// A valid prediction: 2 plans, 2 humans, 2 joint modes (0.25, 0.75), H = 3.
Prediction ValidTwoByTwo() {
  Prediction p;
  p.Resize(2, 2, 2, 3);
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 2; ++a) {
      p.probs[(b * 2 + a) * 2 + 0] = 0.25;
      p.probs[(b * 2 + a) * 2 + 1] = 0.75;
    }
  }
  return p;
}

std::string ValidateError(const Prediction& p) {
  return ErrorOf([&] { ValidatePrediction(p, 2, 2, 3, "test-predictor"); });
}

TEST(PredictionTest, ResizeAllocatesZeroedRowMajorArrays) {
  Prediction p;
  p.Resize(2, 3, 4, 5);
  EXPECT_EQ(p.num_plans, 2);
  EXPECT_EQ(p.num_humans, 3);
  EXPECT_EQ(p.num_modes, 4);
  EXPECT_EQ(p.horizon, 5);
  ASSERT_EQ(p.probs.size(), 24u);
  ASSERT_EQ(p.positions.size(), 120u);
  for (double q : p.probs) EXPECT_EQ(q, 0.0);
  // Index layout [B, A, K, H]: (1, 2, 3, 4) is the last element.
  p.positions.back() = Point2{7.0, 8.0};
  EXPECT_EQ(p.at(1, 2, 3, 4).x_m, 7.0);
  p.probs[(1 * 3 + 2) * 4 + 1] = 0.5;
  EXPECT_EQ(p.prob(1, 2, 1), 0.5);
}

TEST(PredictionTest, ResizeShrinksAndClearsOldValues) {
  Prediction p;
  p.Resize(1, 1, 1, 2);
  p.positions[0] = Point2{1.0, 1.0};
  p.Resize(1, 1, 1, 1);
  ASSERT_EQ(p.positions.size(), 1u);
  EXPECT_EQ(p.positions[0].x_m, 0.0);
}

TEST(ValidatePredictionTest, AcceptsAValidJointPrediction) {
  EXPECT_EQ(ValidateError(ValidTwoByTwo()), "");
}

TEST(ValidatePredictionTest, AcceptsAnEmptyPredictionWithNoHumans) {
  Prediction p;
  p.Resize(4, 0, 1, 30);
  EXPECT_EQ(ErrorOf([&] { ValidatePrediction(p, 4, 0, 30, "x"); }), "");
}

TEST(ValidatePredictionTest, RejectsWrongShapeNamingTheField) {
  Prediction p = ValidTwoByTwo();
  EXPECT_THAT(ErrorOf([&] { ValidatePrediction(p, 3, 2, 3, "test-predictor"); }),
              HasSubstr("test-predictor: prediction num_plans = 2: expected 3"));
  EXPECT_THAT(ErrorOf([&] { ValidatePrediction(p, 2, 1, 3, "x"); }),
              HasSubstr("num_humans = 2: expected 1"));
  EXPECT_THAT(ErrorOf([&] { ValidatePrediction(p, 2, 2, 4, "x"); }),
              HasSubstr("horizon = 3: expected 4"));
  Prediction no_modes;
  no_modes.Resize(2, 2, 0, 3);
  EXPECT_THAT(ValidateError(no_modes), HasSubstr("num_modes = 0: must be >= 1"));
  Prediction short_probs = ValidTwoByTwo();
  short_probs.probs.pop_back();
  EXPECT_THAT(ValidateError(short_probs), HasSubstr("probs has 7 values: expected [B, A, K]"));
  Prediction short_positions = ValidTwoByTwo();
  short_positions.positions.pop_back();
  EXPECT_THAT(ValidateError(short_positions),
              HasSubstr("positions has 23 rows: expected [B, A, K, H]"));
}

TEST(ValidatePredictionTest, RejectsNonFiniteValues) {
  Prediction p = ValidTwoByTwo();
  p.positions[(((1 * 2 + 1) * 2 + 0) * 3) + 2].y_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ValidateError(p), HasSubstr("positions[plan 1, human 1, mode 0, row 2]"));
  Prediction q = ValidTwoByTwo();
  q.probs[1] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ValidateError(q), HasSubstr("probs[plan 0, human 0, mode 1] = inf: must be finite"));
}

TEST(ValidatePredictionTest, RejectsNegativeProbability) {
  Prediction p = ValidTwoByTwo();
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 2; ++a) {
      p.probs[(b * 2 + a) * 2 + 0] = -0.25;
      p.probs[(b * 2 + a) * 2 + 1] = 1.25;
    }
  }
  EXPECT_THAT(ValidateError(p), HasSubstr("probs[plan 0, human 0, mode 0] = -0.25: must be >= 0"));
}

TEST(ValidatePredictionTest, RejectsProbabilitiesNotSummingToOne) {
  Prediction p = ValidTwoByTwo();
  for (int a = 0; a < 2; ++a) p.probs[(1 * 2 + a) * 2 + 1] = 0.7;
  EXPECT_THAT(ValidateError(p), HasSubstr("probs[plan 1, human 0, :] sum to 0.95: must sum to 1"));
  // Within 1e-6 is accepted.
  Prediction close = ValidTwoByTwo();
  for (int a = 0; a < 2; ++a) close.probs[(1 * 2 + a) * 2 + 1] = 0.75 + 5e-7;
  EXPECT_EQ(ValidateError(close), "");
}

TEST(ValidatePredictionTest, RejectsModesThatAreNotJoint) {
  Prediction p = ValidTwoByTwo();
  // Human 1 of plan 0 has its own probabilities (they still sum to 1).
  p.probs[(0 * 2 + 1) * 2 + 0] = 0.5;
  p.probs[(0 * 2 + 1) * 2 + 1] = 0.5;
  EXPECT_THAT(ValidateError(p), HasSubstr("probs[plan 0, human 1, mode 0] = 0.5 differs from "
                                          "human 0's 0.25: modes must be joint"));
}

SceneSnapshot OneHumanScene() {
  SceneSnapshot scene;
  scene.dt_s = 0.1;
  AgentTrack h;
  h.agent = 1;
  h.id = "a1";
  h.history = {State{0, 0, 0, 1}};
  h.observed = {1};
  scene.humans.push_back(h);
  return scene;
}

EgoPlans OnePlan(int horizon) {
  EgoPlans plans;
  plans.num_plans = 1;
  plans.horizon = horizon;
  plans.states.assign(horizon, State{});
  return plans;
}

TEST(ValidatePredictInputsTest, AcceptsValidInputs) {
  EXPECT_EQ(ErrorOf([] { ValidatePredictInputs(OneHumanScene(), OnePlan(3), "p"); }), "");
}

TEST(ValidatePredictInputsTest, RejectsEachBadInputNamingTheField) {
  {
    SceneSnapshot s = OneHumanScene();
    s.dt_s = 0;
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(s, OnePlan(3), "p"); }),
                HasSubstr("p: scene.dt_s = 0: must be finite and > 0"));
  }
  {
    EgoPlans plans = OnePlan(3);
    plans.num_plans = 0;
    plans.states.clear();
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(OneHumanScene(), plans, "p"); }),
                HasSubstr("plans.num_plans = 0: must be >= 1"));
  }
  {
    EgoPlans plans = OnePlan(3);
    plans.horizon = 0;
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(OneHumanScene(), plans, "p"); }),
                HasSubstr("plans.horizon = 0: must be >= 1"));
  }
  {
    EgoPlans plans = OnePlan(3);
    plans.states.pop_back();
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(OneHumanScene(), plans, "p"); }),
                HasSubstr("plans.states has 2 rows: expected num_plans * horizon = 1 * 3 = 3"));
  }
  {
    EgoPlans plans = OnePlan(3);
    plans.states[2].speed_mps = std::nan("");
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(OneHumanScene(), plans, "p"); }),
                HasSubstr("plans.states[plan 0, row 2] is not finite"));
  }
  {
    SceneSnapshot s = OneHumanScene();
    s.humans[0].history.clear();
    s.humans[0].observed.clear();
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(s, OnePlan(3), "p"); }),
                HasSubstr("scene.humans[0] (\"a1\").history is empty"));
  }
  {
    SceneSnapshot s = OneHumanScene();
    s.humans[0].observed = {1, 1};
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(s, OnePlan(3), "p"); }),
                HasSubstr("observed has 2 rows, history 1"));
  }
  {
    SceneSnapshot s = OneHumanScene();
    s.humans[0].history.back().x_m = std::numeric_limits<double>::infinity();
    EXPECT_THAT(ErrorOf([&] { ValidatePredictInputs(s, OnePlan(3), "p"); }),
                HasSubstr("history.back() is not finite"));
  }
}

}  // namespace
}  // namespace hindsight
