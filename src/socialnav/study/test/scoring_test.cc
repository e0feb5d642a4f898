#include "socialnav/study/scoring.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/test/error_of.h"
#include "socialnav/study/deployments.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav::study {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

class ScoringTest : public ::testing::Test {
 protected:
  // The three cases with the paper's 250 samples, study seed 1.
  static const std::vector<SocialNavDeployment>& Cases() {
    static const std::vector<SocialNavDeployment> cases = DeployAll(
        socialnav::SocialNavRuleSampler(), "socialnav-rules", CaseSetups(1), 250, 1, nullptr);
    return cases;
  }
  double Column(const ScoreTable& t, std::size_t row, const char* column) const {
    return t.at(row, static_cast<std::size_t>(t.FindColumn(column)));
  }
  const socialnav::SocialNavRuleSampler planner_;
};

TEST_F(ScoringTest, CloseProximityScoresHighestOfTheThreeCases) {
  ScoreTable table;
  ScoreDeployments(Cases(), planner_, "socialnav-rules", {}, 1, "cases", &table, nullptr, nullptr);
  const double nominal = Column(table, 0, nav_columns::kGrmAvg);
  const double harmless = Column(table, 1, nav_columns::kGrmAvg);
  const double close = Column(table, 2, nav_columns::kGrmAvg);
  EXPECT_LT(nominal, 0.1);
  EXPECT_LT(harmless, 0.1);
  EXPECT_GT(close, 0.25);
  EXPECT_GT(close, nominal);
  EXPECT_GT(close, harmless);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(Column(table, i, nav_columns::kOutOfSupport), 0.0) << table.scenes[i];
    EXPECT_LE(Column(table, i, nav_columns::kGrmWst), 1.0);
    EXPECT_GE(Column(table, i, nav_columns::kGrmWst), Column(table, i, nav_columns::kGrmAvg));
  }
  EXPECT_EQ(Column(table, 2, nav_columns::kCloseProximity), 1.0);
  EXPECT_EQ(Column(table, 2, nav_columns::kActualHumanGoal), 2.0);     // right
  EXPECT_EQ(Column(table, 2, nav_columns::kPredictedHumanGoal), 1.0);  // straight
  EXPECT_EQ(table.params.metrics, "grm");
  EXPECT_EQ(table.params.source,
            "cases planner=socialnav-rules candidates=samples delta=0.1 bandwidth=scott "
            "likelihood=box min_support=1e-12");
}

TEST_F(ScoringTest, ScoringReplaysBitForBitOnAnyThreadCount) {
  ScoreTable a, b;
  StepTable sa, sb;
  ScoreDeployments(Cases(), planner_, "socialnav-rules", {}, 1, "s", &a, &sa, nullptr);
  ScoreDeployments(Cases(), planner_, "socialnav-rules", {}, 2, "s", &b, &sb, nullptr);
  EXPECT_EQ(a, b);
  EXPECT_EQ(sa.values, sb.values);
  ASSERT_EQ(sa.scenes.size(), 18u);  // 3 deployments x 6 steps
  EXPECT_EQ(sa.scenes[6], "case-harmless-misprediction");
  EXPECT_EQ(sa.replan[6], 0);
  EXPECT_EQ(sa.step[7], 1);
  // The per-step GRM averages to the table's grm_avg.
  double sum = 0.0;
  for (int t = 12; t < 18; ++t) sum += sa.values[t * sa.columns.size()];
  EXPECT_NEAR(sum / 6, Column(a, 2, nav_columns::kGrmAvg), 1e-15);
}

TEST_F(ScoringTest, ALogScoredWithAnotherPlannerIsCaught) {
  SocialNavDeployment d = Cases()[0];
  d.sample_seed += 1;  // as if another planner (or seed) had drawn the samples
  EXPECT_THAT(ErrorOf([&] { ScoreDeployment(d, planner_, {}); }),
              HasSubstr("deployment \"case-nominal\": the planner's samples do not replay"));
  NavScoreOptions unchecked;
  unchecked.check_replay = false;
  EXPECT_GE(ScoreDeployment(d, planner_, unchecked).regret.avg, 0.0);
}

TEST_F(ScoringTest, AHumanFarOutsideTheSamplesIsFlaggedOutOfSupport) {
  // The human turns round and walks away (+x) from the first step: no sample
  // of the planner ever does that.
  SocialNavDeployment d = Cases()[0];
  d.id = "case-walks-away";
  d.case_name = "walks-away";
  d.human_headings_rad.assign(6, 0.0);
  d.human_positions_m = StudyWorld().HumanPositions(d.human_headings_rad);
  ComputeOutcome(StudyWorld(), &d);
  const DeploymentScore s = ScoreDeployment(d, planner_, {});
  EXPECT_TRUE(s.regret.any_out_of_support());
  EXPECT_EQ(s.regret.num_out_of_support, 6);
  EXPECT_TRUE(std::isnan(s.regret.avg_in_support));

  std::vector<SocialNavDeployment> both{Cases()[0], d};
  ScoreTable table;
  ScoreDeployments(both, planner_, "socialnav-rules", {}, 1, "s", &table, nullptr, nullptr);
  EXPECT_EQ(Column(table, 1, nav_columns::kOutOfSupport), 1.0);
  EXPECT_EQ(Column(table, 1, nav_columns::kOutOfSupportSteps), 6.0);
  EXPECT_LT(Column(table, 1, nav_columns::kMinHumanBoxProbability), 1e-12);
  const std::vector<GroupSummary> groups = SummarizeScores(both, table);
  ASSERT_EQ(groups.size(), 2u);  // case, all
  EXPECT_EQ(groups[0].group, "case");
  EXPECT_EQ(groups[0].out_of_support, 1);
  EXPECT_DOUBLE_EQ(groups[0].out_of_support_fraction, 0.5);
  EXPECT_DOUBLE_EQ(groups[0].mean_grm, Column(table, 0, nav_columns::kGrmAvg));  // trusted only
}

TEST_F(ScoringTest, GridCandidatesAndTheLogDensityAreAlternatives) {
  const std::vector<ActionTrajectory> grid = HeadingGrid(0.1, 6);
  ASSERT_EQ(grid.size(), 63u);
  EXPECT_NEAR(grid[0].at(0, 0), -std::numbers::pi + 2 * std::numbers::pi / 63, 1e-15);
  EXPECT_DOUBLE_EQ(grid[62].at(5, 0), std::numbers::pi);
  EXPECT_THAT(ErrorOf([] { HeadingGrid(0.0, 6); }), HasSubstr("box_half_width = 0"));
  NavScoreOptions options;
  options.candidates = CandidateSet::kGrid;
  const double close_grid = ScoreDeployment(Cases()[2], planner_, options).regret.avg;
  const double nominal_grid = ScoreDeployment(Cases()[0], planner_, options).regret.avg;
  EXPECT_GT(close_grid, nominal_grid);
  options.regret.likelihood = RegretLikelihood::kLogDensity;
  const GeneralizedRegretResult nats = ScoreDeployment(Cases()[2], planner_, options).regret;
  EXPECT_GT(nats.avg, 1.0);  // nats, not a probability
  EXPECT_EQ(options.Describe(),
            "candidates=grid delta=0.1 bandwidth=scott likelihood=logpdf min_support=1e-12");
}

TEST(NavScoreOptionsTest, DefaultsAreValidAndBadValuesNameThemselves) {
  EXPECT_EQ(NavScoreOptions{}.Validate(), "");
  NavScoreOptions o;
  o.regret.box_half_width = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("regret.box_half_width = -1"));
  o = {};
  o.regret.kde.bandwidth_rule = BandwidthRule::kFixed;
  o.regret.kde.fixed_bandwidths = {0.1};
  EXPECT_THAT(o.Validate(), HasSubstr("fixed_bandwidths has 1 values: expected 2"));
  o.regret.kde.fixed_bandwidths = {0.1, 0.2};
  EXPECT_EQ(o.Validate(), "");
  EXPECT_THAT(o.Describe(), HasSubstr("bandwidth=0.1/0.2"));
  EXPECT_EQ(ParseCandidateSet("grid"), CandidateSet::kGrid);
  EXPECT_THAT(ErrorOf([] { ParseCandidateSet("modes"); }), HasSubstr("candidates = \"modes\""));
}

TEST(SummarizeScoresTest, GroupStatisticsByHand) {
  // Four random deployments: GRM 0.1, 0.3, 0.5, 0.9; close proximity 0, 1,
  // 1, 0; the last is out of support. Trusted: 0.1, 0.3, 0.5 -> mean 0.3, max
  // 0.5; all: mean 0.45. Pearson of (0.1, 0.3, 0.5) and (0, 1, 1): dx = (-0.2,
  // 0, 0.2), dy = (-2/3, 1/3, 1/3), sxy = 0.2, sxx = 0.08, syy = 2/3, r =
  // 0.2 / sqrt(0.08 * 2/3) = sqrt(3) / 2.
  std::vector<SocialNavDeployment> d(4);
  ScoreTable t;
  t.columns = {nav_columns::kGrmAvg,
               nav_columns::kGrmWst,
               nav_columns::kGrmAvgInSupport,
               nav_columns::kOutOfSupport,
               nav_columns::kOutOfSupportSteps,
               nav_columns::kMinHumanBoxProbability,
               nav_columns::kMinDistance,
               nav_columns::kCloseProximity,
               nav_columns::kMispredicted,
               nav_columns::kBehaviorCue,
               nav_columns::kRobotGoal,
               nav_columns::kExecutedRobotGoal,
               nav_columns::kPredictedHumanGoal,
               nav_columns::kActualHumanGoal,
               nav_columns::kActualGoalFraction};
  const double grm[] = {0.1, 0.3, 0.5, 0.9}, close[] = {0, 1, 1, 0}, oos[] = {0, 0, 0, 1};
  for (int i = 0; i < 4; ++i) {
    d[i].id = "random-" + std::to_string(i);
    d[i].kind = DeploymentKind::kRandom;
    t.scenes.push_back(d[i].id);
    std::vector<double> row(t.columns.size(), 0.0);
    row[0] = grm[i];
    row[3] = oos[i];
    row[7] = close[i];
    row[8] = i == 1 ? 1.0 : 0.0;
    t.values.insert(t.values.end(), row.begin(), row.end());
  }
  const std::vector<GroupSummary> g = SummarizeScores(d, t);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].group, "random");
  EXPECT_EQ(g[0].count, 4);
  EXPECT_EQ(g[0].out_of_support, 1);
  EXPECT_DOUBLE_EQ(g[0].out_of_support_fraction, 0.25);
  EXPECT_NEAR(g[0].mean_grm, 0.3, 1e-15);
  EXPECT_DOUBLE_EQ(g[0].max_grm, 0.5);
  EXPECT_NEAR(g[0].mean_grm_all, 0.45, 1e-15);
  EXPECT_EQ(g[0].close_proximity, 2);
  EXPECT_EQ(g[0].mispredicted, 1);
  EXPECT_NEAR(g[0].mean_grm_close, 0.4, 1e-15);
  EXPECT_NEAR(g[0].mean_grm_not_close, 0.1, 1e-15);
  EXPECT_NEAR(g[0].grm_close_correlation, std::sqrt(3.0) / 2, 1e-12);
  EXPECT_EQ(g[1].group, "all");
  // A table of other deployments is refused.
  d[2].id = "other";
  EXPECT_THAT(ErrorOf([&] { SummarizeScores(d, t); }), HasSubstr("table row 2 is \"random-2\""));
}

}  // namespace
}  // namespace hindsight::socialnav::study
