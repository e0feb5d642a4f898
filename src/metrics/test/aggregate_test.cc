#include "metrics/aggregate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(AggregateTest, AvgRegIsTheMeanNotTheSum) {
  const std::vector<double> grm{0.2, 0.4, 0.9};
  EXPECT_DOUBLE_EQ(MeanIgnoringNaN(grm), 0.5);  // (0.2 + 0.4 + 0.9) / 3
  EXPECT_DOUBLE_EQ(MaxIgnoringNaN(grm), 0.9);
}

TEST(AggregateTest, SkipsNaNSteps) {
  const std::vector<double> v{1.0, kNaN, 3.0};
  const StepAggregate a = AggregateSteps(v);
  EXPECT_DOUBLE_EQ(a.avg, 2.0);
  EXPECT_DOUBLE_EQ(a.wst, 3.0);
  EXPECT_EQ(a.count, 2);
}

TEST(AggregateTest, WorstHandlesAllNegativeValues) {
  const std::vector<double> v{-3.0, kNaN, -1.0};
  EXPECT_DOUBLE_EQ(MaxIgnoringNaN(v), -1.0);
}

TEST(AggregateTest, IsNaNWhenEmptyOrAllNaN) {
  const std::vector<double> all_nan{kNaN, kNaN};
  EXPECT_TRUE(std::isnan(MeanIgnoringNaN(all_nan)));
  EXPECT_TRUE(std::isnan(MaxIgnoringNaN(all_nan)));
  EXPECT_TRUE(std::isnan(MeanIgnoringNaN({})));
  EXPECT_TRUE(std::isnan(MaxIgnoringNaN({})));
  EXPECT_EQ(AggregateSteps({}).count, 0);
}

}  // namespace
}  // namespace hindsight
