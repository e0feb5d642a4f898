#include "metrics/regret.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

const double kLn3 = std::log(3.0);

TEST(GeneralizedRegretTest, MatchesHandComputedTwoCandidateCase) {
  // rewards {0, ln 3}, beta = 1: exp(r) = {1, 3}, P = {1/4, 3/4}.
  // Executed 0: GRM = 3/4 - 1/4 = 0.5, RM = ln 3 - 0 = ln 3.
  const std::vector<double> rewards{0.0, kLn3};
  const RegretResult r = ComputeRegret(rewards, 0, 1.0);
  EXPECT_NEAR(r.grm, 0.5, 1e-15);
  EXPECT_NEAR(r.rm, kLn3, 1e-15);
  EXPECT_EQ(r.best, 1);
  EXPECT_EQ(r.executed, 0);
  EXPECT_NEAR(r.p_exec, 0.25, 1e-15);
  EXPECT_NEAR(r.p_best, 0.75, 1e-15);
  EXPECT_DOUBLE_EQ(r.r_exec, 0.0);
  EXPECT_DOUBLE_EQ(r.r_best, kLn3);
}

TEST(GeneralizedRegretTest, IsZeroWhenExecutedIsHindsightOptimal) {
  const std::vector<double> rewards{-2.0, 5.0, 1.0};
  const RegretResult r = ComputeRegret(rewards, 1, 1.0);
  EXPECT_EQ(r.grm, 0.0);
  EXPECT_EQ(r.rm, 0.0);
  EXPECT_EQ(r.best, 1);
}

TEST(GeneralizedRegretTest, TiedBestGoesToLowestIndexAndExecutingATieCostsNothing) {
  // Candidates 1 and 2 share the best reward 3; best is 1, and executing 2
  // has P equal to P(best): both regrets are exactly 0.
  const std::vector<double> rewards{1.0, 3.0, 3.0};
  const RegretResult r = ComputeRegret(rewards, 2, 1.0);
  EXPECT_EQ(r.best, 1);
  EXPECT_EQ(r.rm, 0.0);
  EXPECT_EQ(r.grm, 0.0);
}

TEST(GeneralizedRegretTest, OneCandidateHasZeroRegretAndProbabilityOne) {
  const std::vector<double> rewards{-7.5};
  const RegretResult r = ComputeRegret(rewards, 0, 1.0);
  EXPECT_EQ(r.rm, 0.0);
  EXPECT_EQ(r.grm, 0.0);
  EXPECT_EQ(r.p_exec, 1.0);
  EXPECT_EQ(r.best, 0);
}

TEST(GeneralizedRegretTest, DoesNotOverflowForLargeRewards) {
  // r = {1e4, 1e4 - ln 3, -1e4}: relative to the max, exp(r - max) =
  // {1, 1/3, e^-2e4 ~ 0} -> P = {3/4, 1/4, 0}. Naive exp(1e4) is inf.
  const std::vector<double> rewards{1e4, 1e4 - kLn3, -1e4};
  const RegretResult r = ComputeRegret(rewards, 1, 1.0);
  EXPECT_TRUE(std::isfinite(r.grm));
  EXPECT_NEAR(r.grm, 0.5, 1e-9);
  EXPECT_NEAR(r.rm, kLn3, 1e-9);
  const RegretResult worst = ComputeRegret(rewards, 2, 1.0);
  EXPECT_NEAR(worst.grm, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(worst.rm, 2e4);
  // All very negative: no underflow to 0/0, uniform.
  const std::vector<double> low{-1e4, -1e4, -1e4, -1e4};
  const RegretResult u = ComputeRegret(low, 3, 1.0);
  EXPECT_DOUBLE_EQ(u.p_exec, 0.25);
  EXPECT_EQ(u.grm, 0.0);
}

TEST(GeneralizedRegretTest, BetaZeroIsUniformAndGivesZeroGrm) {
  const std::vector<double> rewards{0.0, 10.0, -3.0, 2.0};
  const RegretResult r = ComputeRegret(rewards, 2, 0.0);
  EXPECT_EQ(r.grm, 0.0);
  EXPECT_DOUBLE_EQ(r.p_exec, 0.25);
  EXPECT_DOUBLE_EQ(r.rm, 13.0);  // RM does not depend on beta
}

TEST(GeneralizedRegretTest, BetaScalesRewards) {
  // beta = 2 on {0, ln 3 / 2} is beta = 1 on {0, ln 3}: P = {1/4, 3/4}.
  const std::vector<double> rewards{0.0, kLn3 / 2.0};
  EXPECT_NEAR(ComputeRegret(rewards, 0, 2.0).grm, 0.5, 1e-15);
}

TEST(GeneralizedRegretTest, ThrowsOnInvalidInput) {
  const std::vector<double> rewards{0.0, 1.0};
  const std::vector<double> none;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ComputeRegret(none, 0, 1.0), InvalidInput);
  EXPECT_THROW(ComputeRegret(rewards, -1, 1.0), InvalidInput);
  EXPECT_THROW(ComputeRegret(rewards, 2, 1.0), InvalidInput);
  EXPECT_THROW(ComputeRegret(rewards, 0, -0.5), InvalidInput);
  EXPECT_THROW(ComputeRegret(rewards, 0, nan), InvalidInput);
  EXPECT_THROW(ComputeRegret(rewards, 0, inf), InvalidInput);
  const std::vector<double> bad{0.0, nan};
  EXPECT_THROW(ComputeRegret(bad, 0, 1.0), InvalidInput);
  try {
    ComputeRegret(rewards, 5, 1.0);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("executed = 5"), std::string::npos) << e.what();
  }
}

TEST(ChoiceProbabilitiesTest, MatchesHandComputedValuesAndSumsToOne) {
  // rewards {0, ln 2, ln 5}, beta = 1: exp = {1, 2, 5}, P = {1/8, 2/8, 5/8}.
  const std::vector<double> rewards{0.0, std::log(2.0), std::log(5.0)};
  std::vector<double> p(3);
  ChoiceProbabilities(rewards, 1.0, p);
  EXPECT_NEAR(p[0], 0.125, 1e-15);
  EXPECT_NEAR(p[1], 0.25, 1e-15);
  EXPECT_NEAR(p[2], 0.625, 1e-15);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-15);
}

TEST(ChoiceProbabilitiesTest, ThrowsOnSizeMismatchOrEmpty) {
  const std::vector<double> rewards{0.0, 1.0};
  std::vector<double> p(3);
  EXPECT_THROW(ChoiceProbabilities(rewards, 1.0, p), InvalidInput);
  std::vector<double> none;
  EXPECT_THROW(ChoiceProbabilities(none, 1.0, none), InvalidInput);
}

// The paper's illustrative point (docs/method.md §1: RM 11.4 vs 11.7 ranks two scenes
// the wrong way round, GRM 0.56 vs 0.34 the right way). Our own vectors, beta = 1:
//
//   Scene A: rewards {0, -11.4}, executed 1.
//     RM_A = 11.4. P = {1, e^-11.4} / (1 + e^-11.4), so
//     GRM_A = (1 - e^-11.4) / (1 + e^-11.4) = tanh(5.7) ~ 0.99998.
//   Scene B: rewards {0 x 9, -11.7}, executed 9 (the last).
//     RM_B = 11.7. P(best) = 1 / (9 + e^-11.7), P(exec) = e^-11.7 / (9 + e^-11.7),
//     GRM_B = (1 - e^-11.7) / (9 + e^-11.7) ~ 0.11111.
//
// RM says B is the worse failure (11.7 > 11.4); GRM says A (0.99998 > 0.111).
// Why: in A there is one alternative and it is clearly best, so the planner's
// own likelihood model puts almost all its mass on the action it did not take;
// in B nine equally good alternatives share the probability mass, so no single
// one was "the" action the planner should have chosen with confidence, and the
// probability gap is small. Raw reward gaps ignore how the rest of the
// candidate set looks; probabilities, normalised per context, do not.
TEST(GeneralizedRegretTest, RanksScenesDifferentlyFromCanonicalRegret) {
  const std::vector<double> scene_a{0.0, -11.4};
  std::vector<double> scene_b(9, 0.0);
  scene_b.push_back(-11.7);
  const RegretResult a = ComputeRegret(scene_a, 1, 1.0);
  const RegretResult b = ComputeRegret(scene_b, 9, 1.0);

  EXPECT_NEAR(a.rm, 11.4, 1e-12);
  EXPECT_NEAR(b.rm, 11.7, 1e-12);
  EXPECT_NEAR(a.grm, std::tanh(5.7), 1e-12);
  EXPECT_NEAR(b.grm, (1.0 - std::exp(-11.7)) / (9.0 + std::exp(-11.7)), 1e-12);

  EXPECT_LT(a.rm, b.rm);    // canonical regret: B worse
  EXPECT_GT(a.grm, b.grm);  // generalized regret: A worse
}

// The paper's illustrative numbers exactly: RM 11.4 vs 11.7, GRM 0.56 vs 0.34
// at beta = 1 ("Not All Errors Are Made Equal", CoRL 2024).
TEST(GeneralizedRegretTest, ReproducesThePapersIllustrativeNumbers) {
  // Scene A: rewards {0, ln 0.786, -11.4}, executed 2.
  //   exp(r) = {1, 0.786, e^-11.4 = 1.1196e-5}, Z = 1.7860112.
  //   P_best = 1 / Z = 0.559907, P_exec = 1.1196e-5 / Z = 6.27e-6.
  //   RM = 0 - (-11.4) = 11.4; GRM = 0.559907 - 0.000006 = 0.559901 ~ 0.56.
  const std::vector<double> scene_a{0.0, std::log(0.786), -11.4};
  // Scene B: rewards {0, ln 0.9706, ln 0.9706, -11.7}, executed 3.
  //   exp(r) = {1, 0.9706, 0.9706, e^-11.7 = 8.295e-6}, Z = 2.9412083.
  //   P_best = 1 / Z = 0.339996, P_exec = 8.295e-6 / Z = 2.82e-6.
  //   RM = 0 - (-11.7) = 11.7; GRM = 0.339996 - 0.000003 = 0.339994 ~ 0.34.
  const std::vector<double> scene_b{0.0, std::log(0.9706), std::log(0.9706), -11.7};
  const RegretResult a = ComputeRegret(scene_a, 2, 1.0);
  const RegretResult b = ComputeRegret(scene_b, 3, 1.0);

  EXPECT_NEAR(a.rm, 11.4, 1e-12);
  EXPECT_NEAR(b.rm, 11.7, 1e-12);
  EXPECT_NEAR(a.grm, 0.56, 5e-3);
  EXPECT_NEAR(b.grm, 0.34, 5e-3);
  EXPECT_EQ(a.best, 0);
  EXPECT_EQ(b.best, 0);

  EXPECT_LT(a.rm, b.rm);    // canonical regret ranks B as the worse failure
  EXPECT_GT(a.grm, b.grm);  // generalized regret ranks A as the worse one
}

}  // namespace
}  // namespace hindsight
