#include "metrics/failure_sets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Five scenes, worked out by hand below. Rows are scenes a..e (indices 0..4).
//            grm_avg grm_wst rm_avg rm_wst ade_avg trfd_maxq trfd_flag
//   a  (0)     0.30    0.40    3.0    3.0    1.0     0.90       1
//   b  (1)     0.10    0.90    5.0    6.0    2.0     0.10       0
//   c  (2)     0.50    0.60    1.0    2.0    0.5     0.85       1
//   d  (3)      NaN     NaN    2.0    2.0    3.0     0.50       0
//   e  (4)     0.10    0.20    4.0    4.0    NaN     0.00       0
// No ade_wst, fde, minade, minfde columns.
ScoreTable HandTable() {
  ScoreTable t;
  t.columns = {"replans", "grm_avg", "grm_wst",   "rm_avg",
               "rm_wst",  "ade_avg", "trfd_maxq", "trfd_flag"};
  t.scenes = {"a", "b", "c", "d", "e"};
  t.values = {
      4, 0.30, 0.40, 3.0, 3.0, 1.0,  0.90, 1,  //
      4, 0.10, 0.90, 5.0, 6.0, 2.0,  0.10, 0,  //
      4, 0.50, 0.60, 1.0, 2.0, 0.5,  0.85, 1,  //
      4, kNaN, kNaN, 2.0, 2.0, 3.0,  0.50, 0,  //
      4, 0.10, 0.20, 4.0, 4.0, kNaN, 0.00, 0,
  };
  return t;
}

TEST(RankingColumnTest, IsTheAggregateColumnAndMaxQForTrfd) {
  EXPECT_EQ(RankingColumn("grm", Aggregate::kMean), "grm_avg");
  EXPECT_EQ(RankingColumn("minfde", Aggregate::kWorst), "minfde_wst");
  EXPECT_EQ(RankingColumn("trfd", Aggregate::kMean), "trfd_maxq");
  EXPECT_EQ(RankingColumn("trfd", Aggregate::kWorst), "trfd_maxq");  // aggregate n/a
}

TEST(RankingColumnTest, UnknownMetricThrowsNamingIt) {
  EXPECT_THROW(RankingColumn("nosuch", Aggregate::kMean), InvalidInput);
  const std::string why = ErrorOf([] { RankingColumn("nosuch", Aggregate::kMean); });
  EXPECT_THAT(why, HasSubstr("nosuch: not a metric"));
  EXPECT_THAT(why, HasSubstr("grm, rm, ade, fde, minade, minfde, trfd"));
}

TEST(ParseAggregateTest, ParsesMeanAndWorstAndNamesABadValue) {
  EXPECT_EQ(ParseAggregate("mean"), Aggregate::kMean);
  EXPECT_EQ(ParseAggregate("worst"), Aggregate::kWorst);
  EXPECT_EQ(AggregateName(Aggregate::kWorst), "worst");
  EXPECT_EQ(AggregateName(ParseAggregate(AggregateName(Aggregate::kMean))), "mean");
  EXPECT_THROW(ParseAggregate("median"), InvalidInput);
  EXPECT_THAT(ErrorOf([] { ParseAggregate("median"); }), HasSubstr("median"));
  EXPECT_THAT(ErrorOf([] { ParseAggregate(""); }), HasSubstr("not an aggregate"));
}

TEST(ParseMetricListTest, SplitsOnCommasDroppingSpacesAndEmptyItems) {
  EXPECT_THAT(ParseMetricList(" grm, ,rm,trfd, "), ElementsAre("grm", "rm", "trfd"));
  EXPECT_TRUE(ParseMetricList("").empty());
  EXPECT_THAT(ErrorOf([] { ParseMetricList("grm,nosuch,alsobad"); }),
              HasSubstr("nosuch: not a metric"));
}

TEST(AvailableMetricsTest, ListsTheMetricsWhoseColumnsTheTableHas) {
  const ScoreTable t = HandTable();
  EXPECT_THAT(AvailableMetrics(t, Aggregate::kMean), ElementsAre("grm", "rm", "ade", "trfd"));
  EXPECT_THAT(AvailableMetrics(t, Aggregate::kWorst), ElementsAre("grm", "rm", "trfd"));
  // TRFD needs its flag as well as its ranking score.
  ScoreTable no_flag = t;
  no_flag.columns.back() = "other";
  EXPECT_THAT(AvailableMetrics(no_flag, Aggregate::kMean), ElementsAre("grm", "rm", "ade"));
  EXPECT_TRUE(AvailableMetrics(ScoreTable{}, Aggregate::kMean).empty());
}

TEST(ScoreColumnTest, MissingColumnThrowsNamingItAndWhatTheTableHas) {
  EXPECT_THROW(ScoreColumn(HandTable(), "fde_avg"), InvalidInput);
  const std::string why = ErrorOf([] { ScoreColumn(HandTable(), "fde_avg"); });
  EXPECT_THAT(why, HasSubstr("no column fde_avg"));
  EXPECT_THAT(why, HasSubstr("it has: replans, grm_avg"));
}

TEST(MineTableTest, RanksByTheColumnSkippingNaNAndBreakingTiesById) {
  const ScoreTable t = HandTable();
  // grm_avg: d is NaN, so N = 4; ceil(0.5 x 4) = 2: c (0.5), a (0.3).
  const MineResult grm = MineTable(t, "grm", TopSpec::Fraction(0.5), Aggregate::kMean);
  EXPECT_EQ(grm.column, "grm_avg");
  EXPECT_EQ(grm.num_scored, 4u);
  ASSERT_EQ(grm.scenes.size(), 2u);
  EXPECT_EQ(grm.scenes[0].index, 2u);
  EXPECT_DOUBLE_EQ(grm.scenes[0].score, 0.5);
  EXPECT_EQ(grm.scenes[1].index, 0u);
  EXPECT_DOUBLE_EQ(grm.scenes[1].score, 0.3);
  // Top 3: b and e tie at 0.1, b wins by id.
  const MineResult three = MineTable(t, "grm", TopSpec::Count(3), Aggregate::kMean);
  ASSERT_EQ(three.scenes.size(), 3u);
  EXPECT_EQ(three.scenes[2].index, 1u);
  // Worst aggregate: b (0.9), c (0.6).
  const MineResult wst = MineTable(t, "grm", TopSpec::Count(2), Aggregate::kWorst);
  EXPECT_EQ(wst.column, "grm_wst");
  ASSERT_EQ(wst.scenes.size(), 2u);
  EXPECT_EQ(wst.scenes[0].index, 1u);
  EXPECT_EQ(wst.scenes[1].index, 2u);
}

TEST(MineTableTest, TrfdRanksByMaxQ) {
  // trfd_maxq: a 0.90, c 0.85, d 0.50, b 0.10, e 0.00.
  const MineResult r = MineTable(HandTable(), "trfd", TopSpec::Count(2), Aggregate::kMean);
  EXPECT_EQ(r.column, "trfd_maxq");
  EXPECT_EQ(r.num_scored, 5u);
  ASSERT_EQ(r.scenes.size(), 2u);
  EXPECT_EQ(r.scenes[0].index, 0u);
  EXPECT_EQ(r.scenes[1].index, 2u);
}

TEST(MineTableTest, MissingColumnAndEmptyTable) {
  EXPECT_THAT(ErrorOf([] { MineTable(HandTable(), "ade", TopSpec::Count(1), Aggregate::kWorst); }),
              HasSubstr("ade_wst"));
  ScoreTable empty = HandTable();
  empty.scenes.clear();
  empty.values.clear();
  const MineResult r = MineTable(empty, "rm", TopSpec::Fraction(0.2), Aggregate::kMean);
  EXPECT_EQ(r.num_scored, 0u);
  EXPECT_TRUE(r.scenes.empty());
}

TEST(BuildFailureSetsTest, RankingMetricsTakeTheirTopAndTrfdItsFlaggedScenes) {
  const ScoreTable t = HandTable();
  const std::vector<std::string> metrics{"grm", "rm", "ade", "trfd"};
  const std::vector<FailureSet> sets =
      BuildFailureSets(t, metrics, TopSpec::Count(3), Aggregate::kMean);
  ASSERT_EQ(sets.size(), 4u);
  EXPECT_EQ(sets[0].name, "grm");
  EXPECT_THAT(sets[0].scenes, ElementsAre(2, 0, 1));  // c 0.5, a 0.3, b 0.1 (b < e)
  EXPECT_THAT(sets[1].scenes, ElementsAre(1, 4, 0));  // b 5, e 4, a 3
  EXPECT_THAT(sets[2].scenes, ElementsAre(3, 1, 0));  // d 3, b 2, a 1 (e NaN)
  EXPECT_EQ(sets[3].name, "trfd");
  EXPECT_THAT(sets[3].scenes, ElementsAre(0, 2));  // trfd_flag = 1; --top does not apply

  // Overlap |row n col| / |row|: grm {0,1,2}, rm {0,1,4}, ade {0,1,3}, trfd {0,2}.
  const OverlapMatrix m = ComputeOverlapMatrix(sets);
  EXPECT_DOUBLE_EQ(m.at(0, 3), 2.0 / 3.0);  // grm's failures that TRFD flags: a, c
  EXPECT_DOUBLE_EQ(m.at(3, 0), 1.0);        // every TRFD flag is in grm's top 3
  EXPECT_DOUBLE_EQ(m.at(1, 2), 2.0 / 3.0);  // rm n ade = {a, b}
  EXPECT_DOUBLE_EQ(m.at(3, 1), 0.5);        // trfd n rm = {a}
}

TEST(BuildFailureSetsTest, WorstAggregateAndErrors) {
  const ScoreTable t = HandTable();
  const std::vector<std::string> grm{"grm"};
  EXPECT_THAT(BuildFailureSets(t, grm, TopSpec::Count(2), Aggregate::kWorst)[0].scenes,
              ElementsAre(1, 2));
  const std::vector<std::string> fde{"grm", "fde"};
  EXPECT_THAT(ErrorOf([&] { BuildFailureSets(t, fde, TopSpec::Count(2), Aggregate::kMean); }),
              HasSubstr("no column fde_avg"));
  ScoreTable no_flag = t;
  no_flag.columns.back() = "other";
  const std::vector<std::string> trfd{"trfd"};
  EXPECT_THAT(
      ErrorOf([&] { BuildFailureSets(no_flag, trfd, TopSpec::Count(2), Aggregate::kMean); }),
      HasSubstr("no column trfd_flag"));
  const std::vector<std::string> bad{"nosuch"};
  EXPECT_THAT(ErrorOf([&] { BuildFailureSets(t, bad, TopSpec::Count(2), Aggregate::kMean); }),
              HasSubstr("nosuch: not a metric"));
  EXPECT_TRUE(BuildFailureSets(t, {}, TopSpec::Count(2), Aggregate::kMean).empty());
}

TEST(RankCorrelationMatrixTest, MatchesHandComputedSpearman) {
  const ScoreTable t = HandTable();
  const std::vector<std::string> metrics{"grm", "rm", "ade", "trfd"};
  const CorrelationMatrix m = RankCorrelationMatrix(t, metrics, Aggregate::kMean);
  ASSERT_EQ(m.names.size(), 4u);
  EXPECT_EQ(m.names[3], "trfd");
  EXPECT_DOUBLE_EQ(m.at(0, 0), 1.0);
  // rm vs ade over a, b, c, d (e has no ADE): ranks rm {3, 4, 1, 2}, ade {2, 3, 1, 4};
  // d = {1, 1, 0, -2}, rho = 1 - 6 * 6 / (4 * 15) = 0.4.
  EXPECT_NEAR(m.at(1, 2), 0.4, 1e-12);
  // grm vs trfd_maxq over a, b, c, e (d has no GRM): ranks grm {3, 1.5, 4, 1.5} (b, e tied),
  // trfd {4, 2, 3, 1}; deviations from 2.5: {0.5, -1, 1.5, -1} and {1.5, -0.5, 0.5, -1.5};
  // rho = 3.5 / sqrt(4.5 * 5).
  EXPECT_NEAR(m.at(0, 3), 3.5 / std::sqrt(22.5), 1e-12);
  EXPECT_DOUBLE_EQ(m.at(3, 0), m.at(0, 3));
  EXPECT_THAT(ErrorOf([&] { RankCorrelationMatrix(t, metrics, Aggregate::kWorst); }),
              HasSubstr("ade_wst"));
}

}  // namespace
}  // namespace hindsight

namespace hindsight {
namespace {

TEST(ParseOnlySpecTest, NamesIndexIntoTheComparedMetrics) {
  const std::vector<std::string> metrics{"grm", "rm", "ade"};
  EXPECT_EQ(ParseOnlySpec("grm-rm", metrics), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(ParseOnlySpec("ade-grm-rm", metrics), (std::vector<std::size_t>{2, 0, 1}));
}

TEST(ParseOnlySpecTest, BadSpecsAreOneLineNamingTheSpec) {
  const std::vector<std::string> metrics{"grm", "rm"};
  auto error = [&](std::string_view spec) {
    try {
      ParseOnlySpec(spec, metrics);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("grm-x"), "grm-x: \"x\" is not one of the compared metrics (grm, rm)");
  EXPECT_EQ(error("grm"), "grm: expected A-B[-C...]");
  EXPECT_EQ(error("grm-"), "grm-: \"\" is not one of the compared metrics (grm, rm)");
}

}  // namespace
}  // namespace hindsight
