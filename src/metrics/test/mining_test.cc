#include "metrics/mining.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(TopSpecTest, ParsesFractionsAndCounts) {
  const TopSpec f = TopSpec::Parse("0.2");
  EXPECT_EQ(f.kind, TopSpec::Kind::kFraction);
  EXPECT_DOUBLE_EQ(f.fraction, 0.2);
  const TopSpec n = TopSpec::Parse("20");
  EXPECT_EQ(n.kind, TopSpec::Kind::kCount);
  EXPECT_EQ(n.count, 20u);
  const TopSpec one = TopSpec::Parse("1");  // "1" is the count 1, not 100 %
  EXPECT_EQ(one.kind, TopSpec::Kind::kCount);
  EXPECT_EQ(one.count, 1u);
  EXPECT_EQ(TopSpec::Parse(".25").kind, TopSpec::Kind::kFraction);
}

TEST(TopSpecTest, RejectsValuesThatAreNeitherCountNorFraction) {
  for (const char* bad : {"0", "0.0", "-1", "-0.2", "1.0", "1.5", "2.5", "abc", "", " 3", "3 ",
                          "20x", "nan", "inf", "99999999999999999999999999"}) {
    EXPECT_THROW(TopSpec::Parse(bad), InvalidInput) << "'" << bad << "'";
  }
  try {
    TopSpec::Parse("1.0");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("'1.0'"));
    EXPECT_THAT(e.what(), HasSubstr("integer count"));
    EXPECT_THAT(e.what(), HasSubstr("fraction in (0, 1)"));
  }
  EXPECT_THROW(TopSpec::Fraction(1.0), InvalidInput);
  EXPECT_THROW(TopSpec::Count(0), InvalidInput);
}

TEST(TopSpecTest, FractionTakesCeilOfFTimesN) {
  EXPECT_EQ(TopSpec::Fraction(0.2).Resolve(96), 20u);  // 19.2 -> 20 (the paper's 20 of 96)
  EXPECT_EQ(TopSpec::Fraction(0.25).Resolve(10), 3u);  // 2.5 -> 3
  EXPECT_EQ(TopSpec::Fraction(0.01).Resolve(10), 1u);  // 0.1 -> 1
  EXPECT_EQ(TopSpec::Fraction(0.5).Resolve(10), 5u);   // exact
  // 0.55 * 100 is 55.000000000000007 in doubles; a naive ceil would take 56.
  EXPECT_EQ(TopSpec::Fraction(0.55).Resolve(100), 55u);
  EXPECT_EQ(TopSpec::Fraction(0.2).Resolve(0), 0u);
}

TEST(TopSpecTest, CountIsCappedAtTheNumberOfScenes) {
  EXPECT_EQ(TopSpec::Count(20).Resolve(5), 5u);
  EXPECT_EQ(TopSpec::Count(3).Resolve(5), 3u);
}

TEST(MineTopTest, OrdersByScoreDescendingThenSceneIdAscending) {
  const std::vector<double> scores{1.0, 2.0, 2.0, 0.5, 2.0};
  const std::vector<std::string> ids{"a", "c", "b", "d", "a2"};
  // 2.0 ties: ids "a2" (4) < "b" (2) < "c" (1); then 1.0 (0), then 0.5 (3).
  EXPECT_THAT(MineTop(scores, ids, TopSpec::Count(5)), ElementsAre(4, 2, 1, 0, 3));
  EXPECT_THAT(MineTop(scores, ids, TopSpec::Count(2)), ElementsAre(4, 2));
}

TEST(MineTopTest, NeverMinesNaNAndExcludesItFromTheFraction) {
  // 10 scenes, 2 with NaN scores: N = 8, top 0.25 -> ceil(2.0) = 2 (not
  // ceil(2.5) = 3 as if N were 10).
  const std::vector<double> scores{0.1, kNaN, 0.9, 0.3, kNaN, 0.8, 0.2, 0.4, 0.5, 0.6};
  std::vector<std::string> ids;
  for (int i = 0; i < 10; ++i) ids.push_back("s" + std::to_string(i));
  EXPECT_THAT(MineTop(scores, ids, TopSpec::Fraction(0.25)), ElementsAre(2, 5));
  // A count larger than the scored scenes takes the 8 scored ones, no NaN.
  const auto all = MineTop(scores, ids, TopSpec::Count(20));
  EXPECT_EQ(all.size(), 8u);
  EXPECT_THAT(all, ::testing::Not(::testing::Contains(1)));
  EXPECT_THAT(all, ::testing::Not(::testing::Contains(4)));
}

TEST(MineTopTest, DegenerateInputs) {
  EXPECT_TRUE(MineTop({}, {}, TopSpec::Count(3)).empty());
  const std::vector<double> all_nan{kNaN, kNaN};
  const std::vector<std::string> ids{"a", "b"};
  EXPECT_TRUE(MineTop(all_nan, ids, TopSpec::Fraction(0.5)).empty());
  const std::vector<std::string> one_id{"a"};
  EXPECT_THROW(MineTop(all_nan, one_id, TopSpec::Count(1)), InvalidInput);
}

TEST(MineFlaggedTest, TakesValuesAtLeastOneHalfAndNeverNaN) {
  const std::vector<double> flags{0.0, 1.0, kNaN, 0.5, 0.49};
  EXPECT_THAT(MineFlagged(flags), ElementsAre(1, 3));
  EXPECT_TRUE(MineFlagged({}).empty());
}

}  // namespace
}  // namespace hindsight
