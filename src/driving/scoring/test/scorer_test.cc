#include "driving/scoring/scorer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "driving/io/score_files.h"
#include "driving/reward/tpp.h"
#include "metrics/failure_sets.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

// A 1-lane road along +x; the ego at x = 0 at 10 m/s; a human stopped at
// x = 12 in the lane, observed for `human_rows` steps. One replan at step 0
// with three H = 10 candidates: keep 10 m/s (runs into the human from h = 8),
// brake at 3 m/s² (stops short), and veer off the road.
Deployment SmallScene(int human_rows = 40) {
  Deployment d;
  d.scene = "small";
  d.dt_s = 0.1;
  d.reward = {"tpp", {}};
  d.map.lanes.push_back({"l0", {{-10, 0}, {100, 0}}, 3.6, {}, {}, {}, {}});
  Agent ego{"ego", "vehicle", {4.5, 1.9}, true, {}, {}};
  for (int s = 0; s < 40; ++s) ego.rows.push_back({s * 1.0, 0, 0, 10}), ego.observed.push_back(1);
  Agent human{"a1", "vehicle", {4.5, 1.9}, false, {}, {}};
  for (int s = 0; s < human_rows; ++s)
    human.rows.push_back({12, 0, 0, 0}), human.observed.push_back(1);
  d.agents = {ego, human};
  Replan r;
  r.step = 0;
  r.num_candidates = 3;
  r.horizon = 10;
  for (int h = 1; h <= 10; ++h) r.candidates.push_back({1.0 * h, 0, 0, 10});  // cruise: hits
  for (int h = 1; h <= 10; ++h) r.candidates.push_back({0.5 * h, 0, 0, 10 - 0.3 * h});  // brake
  for (int h = 1; h <= 10; ++h) r.candidates.push_back({1.0 * h, 0.8 * h, 0, 10});  // leaves road
  r.executed = 0;
  HumanPrediction p{1, 2, 10, {0.7, 0.3}, {}};
  for (int h = 1; h <= 10; ++h) p.modes.push_back({12.0 + 0.5 * h, 0});  // predicted to move off
  for (int h = 1; h <= 10; ++h) p.modes.push_back({12.0, 0});            // stays (the truth)
  r.predictions.push_back(p);
  r.predicted_rewards = std::vector<double>{0.5, -100.0};
  d.replans.push_back(r);
  return d;
}

double Column(const SceneScores& s, const MetricSet& m, const std::string& name) {
  const auto cols = SceneColumns(m);
  const auto it = std::find(cols.begin(), cols.end(), name);
  EXPECT_NE(it, cols.end()) << name;
  return s.values[it - cols.begin()];
}

TEST(ScoreOptionsTest, DefaultsAreValidAndBadValuesNameThemselves) {
  EXPECT_EQ(ScoreOptions{}.Validate(), "");
  ScoreOptions o;
  o.beta = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("beta = -1"));
  o = ScoreOptions{};
  o.trfd_p = 1.0;
  EXPECT_THAT(o.Validate(), HasSubstr("trfd_p = 1"));
  EXPECT_THROW(ScoreDeployment(SmallScene(), o), InvalidInput);
}

TEST(ScorerTest, ScoresAgainstTheObservedFutureNotThePrediction) {
  const Deployment d = SmallScene();
  ScoreOptions opt;
  const SceneScores s = ScoreDeployment(d, opt);
  // Independent evaluation: the observed future of a1 is its rows 1..10.
  AgentFuture f{
      {4.5, 1.9}, std::vector<State>(10, State{12, 0, 0, 0}), std::vector<std::uint8_t>(10, 1)};
  const LaneLocator lanes(d.map);
  const RewardContext ctx{d.agents[0].rows[0], {4.5, 1.9}, 0.1, 10, std::span(&f, 1), &lanes};
  TppReward tpp{TppParams{}};
  std::vector<double> r(3);
  tpp.EvaluateExact(ctx, d.replans[0].candidates, r);
  ASSERT_GT(r[1], r[0]);  // braking beats running into the stopped car
  const double rm = std::max({r[0], r[1], r[2]}) - r[0];
  // The default float32 rewards: within 1e-5 relative to max(1, |v|) (docs/method.md §4.2).
  EXPECT_NEAR(Column(s, opt.metrics, "rm_avg"), rm, 1e-5 * std::max(1.0, rm));
  const double z = std::exp(r[0]) + std::exp(r[1]) + std::exp(r[2]);
  EXPECT_NEAR(Column(s, opt.metrics, "grm_avg"),
              (std::exp(std::max({r[0], r[1], r[2]})) - std::exp(r[0])) / z, 1e-5);
  opt.precision = RewardPrecision::kFloat64;  // float64: the same numbers to rounding
  EXPECT_NEAR(Column(ScoreDeployment(d, opt), opt.metrics, "rm_avg"), rm, 1e-12);
  EXPECT_EQ(Column(s, opt.metrics, "replans"), 1);
  // Most likely mode moves 0.5 m/step away: ADE = mean of 0.5·h over h=1..10.
  EXPECT_NEAR(Column(s, opt.metrics, "ade_avg"), 2.75, 1e-12);
  EXPECT_NEAR(Column(s, opt.metrics, "fde_avg"), 5.0, 1e-12);
  EXPECT_NEAR(Column(s, opt.metrics, "minade_avg"), 0.0, 1e-12);
  // r_exec is far below 0.5 and above -100: half the predictions are better.
  EXPECT_NEAR(Column(s, opt.metrics, "trfd_maxq"), 0.5, 1e-12);
  EXPECT_EQ(Column(s, opt.metrics, "trfd_flag"), 0.0);
  EXPECT_EQ(s.evaluations, 3u * 10u * 1u);
}

// Candidate row h is the ego at step + h + 1 (docs/method.md §4.1) and is scored
// against the humans' observed rows at the same steps. A human closing in at
// 2 m per step makes a one-row shift change the collision term a lot.
TEST(ScorerTest, CandidateRowsMeetTheObservedRowsOfTheSameSteps) {
  Deployment d;
  d.scene = "approach";
  d.reward = {"tpp", {}};
  Agent ego{"ego", "vehicle", {4.0, 2.0}, true, {}, {}};
  Agent human{"a1", "vehicle", {4.0, 2.0}, false, {}, {}};
  for (int s = 0; s < 30; ++s) {
    ego.rows.push_back({0, 0, 0, 0}), ego.observed.push_back(1);
    human.rows.push_back({30.0 - 2.0 * s, 0, 0, 0}), human.observed.push_back(1);
  }
  d.agents = {ego, human};
  Replan r;
  r.step = 7;
  r.num_candidates = 1;
  r.horizon = 8;
  r.candidates.assign(8, State{0, 0, 0, 0});
  r.executed = 0;
  d.replans.push_back(r);
  ScoreOptions opt;
  opt.keep_steps = true;
  opt.metrics = MetricSet::Parse("rm");
  const SceneScores s = ScoreDeployment(d, opt);
  ASSERT_EQ(StepColumns(opt.metrics)[1], "r_exec");
  const double r_exec = s.step_values[1];

  // The same reward from the human's rows at steps 8..15, written out by hand,
  // and from the rows one step early (what an off-by-one would use).
  auto reward_from = [&](int first_step) {
    AgentFuture f{{4.0, 2.0}, {}, std::vector<std::uint8_t>(8, 1)};
    for (int h = 0; h < 8; ++h) f.states.push_back({30.0 - 2.0 * (first_step + h), 0, 0, 0});
    const RewardContext ctx{ego.rows[7], {4.0, 2.0}, 0.1, 8, std::span(&f, 1), nullptr};
    return TppReward(TppParams{}).Terms(ctx, r.candidates).reward;
  };
  EXPECT_NEAR(r_exec, reward_from(8), 1e-5 * std::max(1.0, std::abs(reward_from(8))));
  EXPECT_GT(std::abs(reward_from(8) - reward_from(7)), 0.1);
}

TEST(ScorerTest, HorizonPastTheEndAndUnobservedHumanAreScored) {
  // The human is observed for 3 rows only: rows 1, 2 of the horizon.
  const Deployment d = SmallScene(3);
  const SceneScores s = ScoreDeployment(d, ScoreOptions{});
  EXPECT_TRUE(std::isfinite(Column(s, MetricSet{}, "grm_avg")));
  EXPECT_NEAR(Column(s, MetricSet{}, "fde_avg"), 1.0, 1e-12);  // FDE at the last observed row h = 2
}

// Regression (issue 14): a reward that overflows (here a candidate speed of
// 1e308, which validation now refuses, built in memory past it) failed the
// whole run with "ChoiceProbabilities: ..." and no scene or replan.
TEST(ScorerTest, AMetricFailureNamesTheSceneAndTheReplan) {
  Deployment d = SmallScene();
  d.replans[0].candidates[3].speed_mps = 1e308;
  const std::string message = [&] {
    try {
      ScoreDeployment(d, ScoreOptions{}, "store.db");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_THAT(message, HasSubstr("store.db: scene \"small\": replans[0]: "));
  EXPECT_THAT(message, HasSubstr("expected finite rewards"));
}

TEST(ScorerTest, SceneWithoutReplansHasOnlyMissingValues) {
  Deployment d = SmallScene();
  d.replans.clear();
  const SceneScores s = ScoreDeployment(d, ScoreOptions{});
  EXPECT_EQ(s.values[0], 0);
  for (std::size_t i = 1; i < s.values.size(); ++i) EXPECT_TRUE(std::isnan(s.values[i])) << i;
}

TEST(ScorerTest, ReplanWithoutPredictionsHasRegretButNoAdeNorTrfd) {
  Deployment d = SmallScene();
  d.replans[0].predictions.clear();
  d.replans[0].predicted_rewards.reset();
  const SceneScores s = ScoreDeployment(d, ScoreOptions{});
  EXPECT_TRUE(std::isfinite(Column(s, MetricSet{}, "grm_avg")));
  EXPECT_TRUE(std::isnan(Column(s, MetricSet{}, "ade_avg")));
  EXPECT_TRUE(std::isnan(Column(s, MetricSet{}, "trfd_flag")));
}

TEST(ScorerTest, SingleCandidateHasZeroRegret) {
  Deployment d = SmallScene();
  Replan& r = d.replans[0];
  r.num_candidates = 1;
  r.candidates.resize(10);
  const SceneScores s = ScoreDeployment(d, ScoreOptions{});
  EXPECT_EQ(Column(s, MetricSet{}, "grm_avg"), 0.0);
  EXPECT_EQ(Column(s, MetricSet{}, "rm_wst"), 0.0);
}

TEST(ScorerTest, MetricSelectionChoosesColumns) {
  const MetricSet m = MetricSet::Parse("grm, trfd");
  EXPECT_EQ(SceneColumns(m),
            (std::vector<std::string>{"replans", "grm_avg", "grm_wst", "trfd_maxq", "trfd_flag"}));
  EXPECT_EQ(m.ToString(), "grm,trfd");
  try {
    MetricSet::Parse("grm,regret");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("\"regret\" is not a metric"));
  }
}

TEST(ScorerTest, UnregisteredRewardIsAClearError) {
  Deployment d = SmallScene();
  d.reward.name = "mystery";
  EXPECT_THROW(ScoreDeployment(d, ScoreOptions{}), InvalidInput);
}

// An in-memory source for the thread-count test.
class VectorSource : public SceneSource {
 public:
  explicit VectorSource(std::vector<Deployment> scenes) : scenes_(std::move(scenes)) {}
  std::size_t size() const override { return scenes_.size(); }
  std::string name() const override { return "memory"; }
  Deployment Load(std::size_t i, int) override { return scenes_[i]; }

 private:
  std::vector<Deployment> scenes_;
};

TEST(ScorerTest, ResultsAreIdenticalWhateverTheThreadCount) {
  std::vector<Deployment> scenes;
  for (int i = 0; i < 9; ++i) {
    Deployment d = SmallScene(5 + 4 * i);
    d.scene = "s" + std::to_string(i);
    d.replans[0].executed = i % 3;
    scenes.push_back(d);
  }
  VectorSource source(scenes);
  ScoreOptions one, three;
  one.threads = 1, three.threads = 3;
  one.keep_steps = three.keep_steps = true;
  ScoreTable a, b;
  StepTable sa, sb;
  ScoreScenes(source, one, &a, &sa, nullptr);
  ScoreScenes(source, three, &b, &sb, nullptr);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.scenes.front(), "s0");
  EXPECT_EQ(sa.values.size(), sb.values.size());
  for (std::size_t i = 0; i < sa.values.size(); ++i)
    EXPECT_TRUE(sa.values[i] == sb.values[i] ||
                (std::isnan(sa.values[i]) && std::isnan(sb.values[i])));
}

// ---------------------------------------------------------------------------
// Closed-loop columns (ScoreOptions::closed_loop).

// SmallScene with the measures `hindsight simulate` stores, worked out by
// hand: 3 frames in contact costing 2.25 in all (severity 0.75).
Deployment SceneWithMeasures() {
  Deployment d = SmallScene();
  d.closed_loop = {{"frames_in_collision", 3.0}, {"total_collision_cost", 2.25},
                   {"collision_severity", 0.75}, {"off_road_frames", 1.0},
                   {"progress_m", 42.5},         {"min_separation_m", -0.3},
                   {"planner_fallbacks", 2.0}};
  return d;
}

ScoreOptions WithClosedLoop() {
  ScoreOptions o;
  o.closed_loop = true;
  return o;
}

TEST(ClosedLoopColumnsTest, AreOffByDefault) {
  EXPECT_FALSE(ScoreOptions{}.closed_loop);
  EXPECT_EQ(SceneColumns(ScoreOptions{}), SceneColumns(MetricSet{}));
  EXPECT_EQ(ScoreDeployment(SceneWithMeasures(), ScoreOptions{}).values.size(),
            SceneColumns(MetricSet{}).size());
}

TEST(ClosedLoopColumnsTest, FollowTheMetricColumnsWithTheLoggedMeasures) {
  EXPECT_EQ(ClosedLoopColumns(),
            (std::vector<std::string>{"collision_cost", "frames_in_collision", "collision_severity",
                                      "off_road_frames", "progress_m", "min_separation_m"}));
  ScoreOptions o = WithClosedLoop();
  o.metrics = MetricSet::Parse("rm");
  EXPECT_EQ(SceneColumns(o),
            (std::vector<std::string>{"replans", "rm_avg", "rm_wst", "collision_cost",
                                      "frames_in_collision", "collision_severity",
                                      "off_road_frames", "progress_m", "min_separation_m"}));
  const SceneScores s = ScoreDeployment(SceneWithMeasures(), o);
  ASSERT_EQ(s.values.size(), 9u);
  // The regret columns are what they are without the flag.
  const SceneScores plain =
      ScoreDeployment(SceneWithMeasures(), ScoreOptions{.metrics = o.metrics});
  EXPECT_EQ(std::vector<double>(s.values.begin(), s.values.begin() + 3), plain.values);
  // total_collision_cost is stored under its own name; planner_fallbacks is not a column.
  EXPECT_EQ(std::vector<double>(s.values.begin() + 3, s.values.end()),
            (std::vector<double>{2.25, 3.0, 0.75, 1.0, 42.5, -0.3}));
}

TEST(ClosedLoopColumnsTest, AMissingMeasureIsNaNAndNoMeasuresAreAllNaN) {
  Deployment d = SceneWithMeasures();
  d.closed_loop.erase(d.closed_loop.begin() + 5);  // min_separation_m: the ego was alone
  std::vector<double> v = ClosedLoopValues(d);
  ASSERT_EQ(v.size(), 6u);
  EXPECT_EQ(v[4], 42.5);
  EXPECT_TRUE(std::isnan(v[5]));
  d.closed_loop.clear();  // a log imported from elsewhere
  const SceneScores s = ScoreDeployment(d, WithClosedLoop());
  const std::size_t first = SceneColumns(MetricSet{}).size();
  ASSERT_EQ(s.values.size(), first + 6);
  for (std::size_t c = first; c < s.values.size(); ++c) EXPECT_TRUE(std::isnan(s.values[c])) << c;
  EXPECT_TRUE(std::isfinite(s.values[1]));  // grm_avg is still scored
}

TEST(ClosedLoopColumnsTest, TablesRoundTripThroughFilesAndMineAndCompareIgnoreThem) {
  std::vector<Deployment> scenes;
  for (int i = 0; i < 4; ++i) {
    Deployment d = SceneWithMeasures();
    d.scene = "s" + std::to_string(i);
    d.replans[0].executed = i % 3;
    d.closed_loop[4].second = 10.0 * i;  // progress_m
    if (i == 3) d.closed_loop.clear();
    scenes.push_back(d);
  }
  VectorSource source(scenes);
  ScoreTable table;
  ScoreScenes(source, WithClosedLoop(), &table, nullptr, nullptr);
  ASSERT_EQ(table.columns, SceneColumns(WithClosedLoop()));
  const int progress = table.FindColumn("progress_m");
  ASSERT_GE(progress, 0);
  EXPECT_EQ(table.at(2, progress), 20.0);
  EXPECT_TRUE(std::isnan(table.at(3, progress)));

  EXPECT_TRUE(ParseScoreTableCsv(ScoreTableToCsv(table), "t.csv") == table);
  EXPECT_TRUE(ParseScoreTableJson(ScoreTableToJson(table), "t.json") == table);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("hindsight_scorer_test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"s.csv", "s.json"}) {
    WriteScoreTable(table, dir / name);
    EXPECT_TRUE(ReadScoreTable(dir / name) == table) << name;
  }
  std::filesystem::remove_all(dir);

  // mine / compare see the metric columns only, as without the extra ones.
  ScoreTable plain;
  ScoreScenes(source, ScoreOptions{}, &plain, nullptr, nullptr);
  EXPECT_EQ(AvailableMetrics(table, Aggregate::kMean), AvailableMetrics(plain, Aggregate::kMean));
  const MineResult mined = MineTable(table, "grm", TopSpec::Count(2), Aggregate::kMean);
  const MineResult mined_plain = MineTable(plain, "grm", TopSpec::Count(2), Aggregate::kMean);
  ASSERT_EQ(mined.scenes.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(mined.scenes[i].index, mined_plain.scenes[i].index);
  const std::vector<std::string> metrics = AvailableMetrics(table, Aggregate::kMean);
  const auto sets = BuildFailureSets(table, metrics, TopSpec::Count(2), Aggregate::kMean);
  const auto plain_sets = BuildFailureSets(plain, metrics, TopSpec::Count(2), Aggregate::kMean);
  ASSERT_EQ(sets.size(), plain_sets.size());
  for (std::size_t i = 0; i < sets.size(); ++i) EXPECT_EQ(sets[i].scenes, plain_sets[i].scenes);
  const CorrelationMatrix rho = RankCorrelationMatrix(table, metrics, Aggregate::kMean);
  const CorrelationMatrix rho_plain = RankCorrelationMatrix(plain, metrics, Aggregate::kMean);
  ASSERT_EQ(rho.values.size(), rho_plain.values.size());
  for (std::size_t i = 0; i < rho.values.size(); ++i)
    EXPECT_TRUE(rho.values[i] == rho_plain.values[i] ||
                (std::isnan(rho.values[i]) && std::isnan(rho_plain.values[i])));
}

}  // namespace
}  // namespace hindsight
