#include "driving/scoring/scene_grm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hindsight {
namespace {

TEST(TopGrmReplansTest, HighestFirstTiesToTheEarlierReplan) {
  std::vector<ReplanReplay> r(4);
  r[0].regret.grm = 0.1;
  r[1].regret.grm = 0.3;
  r[2].regret.grm = 0.1;
  r[3].regret.grm = 0.2;
  EXPECT_EQ(TopGrmReplans(r, 3), (std::vector<std::size_t>{1, 3, 0}));
  EXPECT_EQ(TopGrmReplans(r, 10), (std::vector<std::size_t>{1, 3, 0, 2}));
  EXPECT_TRUE(TopGrmReplans({}, 3).empty());
}

TEST(SummarizeGrmTest, MeanAndWorstOverTheReplans) {
  std::vector<ReplanReplay> r(4);
  r[0].regret.grm = 0.1;
  r[1].regret.grm = 0.5;
  r[2].regret.grm = 0.0;
  r[3].regret.grm = 0.2;
  const StepAggregate g = SummarizeGrm(r);
  EXPECT_DOUBLE_EQ(g.avg, 0.8 / 4);
  EXPECT_EQ(g.wst, 0.5);
  EXPECT_EQ(g.count, 4);
  // One replan: both are its GRM.
  const StepAggregate one = SummarizeGrm(std::span<const ReplanReplay>(r.data(), 1));
  EXPECT_EQ(one.avg, 0.1);
  EXPECT_EQ(one.wst, 0.1);
  // No replans: no value.
  const StepAggregate none = SummarizeGrm({});
  EXPECT_TRUE(std::isnan(none.avg));
  EXPECT_TRUE(std::isnan(none.wst));
  EXPECT_EQ(none.count, 0);
}

}  // namespace
}  // namespace hindsight
