#include "metrics/displacement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"
#include "metrics/aggregate.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(DisplacementTest, MatchesHandComputedValuesOverObservedRowsOnly) {
  // H = 3; the human is observed at rows 0 and 1 only (row 2 holds NaN and a
  // far-off mode point: neither may be read).
  //   observed: (0,0) (1,0) [--]
  //   mode 0:   (0,1) (1,1) (5,5)  errors 1, 1   -> ADE 1,   FDE 1
  //   mode 1:   (0,0) (1,3) (9,9)  errors 0, 3   -> ADE 1.5, FDE 3
  // probs {0.3, 0.7}: most likely is mode 1. minADE_5 = 1, minFDE_5 = 1.
  const std::vector<Point2> modes{{0, 1}, {1, 1}, {5, 5}, {0, 0}, {1, 3}, {9, 9}};
  const std::vector<double> probs{0.3, 0.7};
  const std::vector<Point2> observed{{0, 0}, {1, 0}, {kNaN, kNaN}};
  const std::vector<std::uint8_t> mask{1, 1, 0};
  const auto d = ComputeDisplacement(modes, probs, observed, mask, 5);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->most_likely_mode, 1);
  EXPECT_EQ(d->observed_rows, 2);
  EXPECT_EQ(d->last_observed_row, 1);
  EXPECT_DOUBLE_EQ(d->errors.ade_m, 1.5);
  EXPECT_DOUBLE_EQ(d->errors.fde_m, 3.0);
  EXPECT_DOUBLE_EQ(d->errors.min_ade_m, 1.0);
  EXPECT_DOUBLE_EQ(d->errors.min_fde_m, 1.0);

  // k = 1: the minimum is over the most likely mode alone.
  const auto d1 = ComputeDisplacement(modes, probs, observed, mask, 1);
  EXPECT_DOUBLE_EQ(d1->errors.min_ade_m, 1.5);
  EXPECT_DOUBLE_EQ(d1->errors.min_fde_m, 3.0);
}

TEST(DisplacementTest, MinAdeAndMinFdeAreMinimisedIndependently) {
  // Observed at the origin on all 3 rows.
  //   mode 0: (0,0) (0,0) (3,4)  errors 0, 0, 5 -> ADE 5/3, FDE 5
  //   mode 1: (0,2) (2,0) (0,2)  errors 2, 2, 2 -> ADE 2,   FDE 2
  // minADE comes from mode 0 (5/3), minFDE from mode 1 (2).
  // Equal probabilities: the most likely mode is the lower index, 0.
  const std::vector<Point2> modes{{0, 0}, {0, 0}, {3, 4}, {0, 2}, {2, 0}, {0, 2}};
  const std::vector<double> probs{0.5, 0.5};
  const std::vector<Point2> observed{{0, 0}, {0, 0}, {0, 0}};
  const std::vector<std::uint8_t> mask{1, 1, 1};
  const auto d = ComputeDisplacement(modes, probs, observed, mask, 2);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->most_likely_mode, 0);
  EXPECT_DOUBLE_EQ(d->errors.ade_m, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(d->errors.fde_m, 5.0);
  EXPECT_DOUBLE_EQ(d->errors.min_ade_m, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(d->errors.min_fde_m, 2.0);
}

TEST(DisplacementTest, TopKTakesMostProbableModesWithTiesToLowerIndex) {
  // H = 1, observed at the origin.
  //   mode 0: prob 0.10, error 0   (perfect but least probable)
  //   mode 1: prob 0.45, error 2
  //   mode 2: prob 0.45, error 1
  // Ranked: 1, 2 (tie -> lower index first), 0.
  const std::vector<Point2> modes{{0, 0}, {2, 0}, {0, 1}};
  const std::vector<double> probs{0.10, 0.45, 0.45};
  const std::vector<Point2> observed{{0, 0}};
  const std::vector<std::uint8_t> mask{1};
  auto min_ade = [&](int k) {
    return ComputeDisplacement(modes, probs, observed, mask, k)->errors.min_ade_m;
  };
  EXPECT_DOUBLE_EQ(min_ade(1), 2.0);   // {1}
  EXPECT_DOUBLE_EQ(min_ade(2), 1.0);   // {1, 2}
  EXPECT_DOUBLE_EQ(min_ade(3), 0.0);   // all
  EXPECT_DOUBLE_EQ(min_ade(50), 0.0);  // fewer modes than k: all of them
  EXPECT_EQ(ComputeDisplacement(modes, probs, observed, mask, 1)->most_likely_mode, 1);
}

TEST(DisplacementTest, IsNulloptWithoutObservedRows) {
  const std::vector<Point2> modes{{0, 0}, {1, 1}};
  const std::vector<double> probs{1.0};
  const std::vector<Point2> observed{{kNaN, kNaN}, {kNaN, kNaN}};
  const std::vector<std::uint8_t> mask{0, 0};
  EXPECT_FALSE(ComputeDisplacement(modes, probs, observed, mask, 5).has_value());
  // A zero-length horizon (past the end of the log) has nothing observed either.
  EXPECT_FALSE(ComputeDisplacement({}, probs, {}, {}, 5).has_value());
}

TEST(DisplacementTest, ThrowsOnInvalidInput) {
  const std::vector<Point2> modes{{0, 0}, {1, 1}};
  const std::vector<double> probs{0.4, 0.6};
  const std::vector<Point2> observed{{0, 0}};
  const std::vector<std::uint8_t> mask{1};
  EXPECT_THROW(ComputeDisplacement(modes, probs, observed, mask, 0), InvalidInput);
  EXPECT_THROW(ComputeDisplacement({}, {}, observed, mask, 1), InvalidInput);  // no modes
  const std::vector<std::uint8_t> long_mask{1, 1};
  EXPECT_THROW(ComputeDisplacement(modes, probs, observed, long_mask, 1), InvalidInput);
  const std::vector<Point2> short_modes{{0, 0}};
  EXPECT_THROW(ComputeDisplacement(short_modes, probs, observed, mask, 1), InvalidInput);
  const std::vector<double> negative{-0.1, 1.1};
  EXPECT_THROW(ComputeDisplacement(modes, negative, observed, mask, 1), InvalidInput);
  const std::vector<double> nan_prob{kNaN, 1.0};
  EXPECT_THROW(ComputeDisplacement(modes, nan_prob, observed, mask, 1), InvalidInput);
}

TEST(DisplacementTest, ReplanValueIsMeanOverHumansWithAValue) {
  const std::vector<DisplacementErrors> humans{{1, 2, 3, 4}, {3, 4, 5, 6}};
  const auto mean = MeanOverHumans(humans);
  ASSERT_TRUE(mean.has_value());
  EXPECT_DOUBLE_EQ(mean->ade_m, 2.0);
  EXPECT_DOUBLE_EQ(mean->fde_m, 3.0);
  EXPECT_DOUBLE_EQ(mean->min_ade_m, 4.0);
  EXPECT_DOUBLE_EQ(mean->min_fde_m, 5.0);
  EXPECT_FALSE(MeanOverHumans({}).has_value());
}

TEST(DisplacementTest, SceneValueIsMeanOverReplansThatHaveAny) {
  // Replan 0: humans with ADE 1 and 3 -> 2. Replan 1: no human observed -> NaN.
  // Replan 2: one human, ADE 5 -> 5. Scene: mean of {2, 5} = 3.5 (not
  // (2 + 0 + 5) / 3); worst 5.
  const std::vector<DisplacementErrors> r0{{1, 0, 0, 0}, {3, 0, 0, 0}};
  const std::vector<DisplacementErrors> r2{{5, 0, 0, 0}};
  std::vector<double> per_replan;
  for (const auto& humans : {r0, std::vector<DisplacementErrors>{}, r2}) {
    const auto m = MeanOverHumans(humans);
    per_replan.push_back(m ? m->ade_m : kNaN);
  }
  const StepAggregate scene = AggregateSteps(per_replan);
  EXPECT_DOUBLE_EQ(scene.avg, 3.5);
  EXPECT_DOUBLE_EQ(scene.wst, 5.0);
  EXPECT_EQ(scene.count, 2);
}

}  // namespace
}  // namespace hindsight
