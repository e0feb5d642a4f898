// The runtime monitor: ranking measures worked out by hand, the logistic
// regression on synthetic data, the features of a hand-built log, the
// no-future-leak rule, the model file and the evaluation's lead times.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>

#include "core/error.h"
#include "driving/monitor/evaluation.h"
#include "driving/monitor/features.h"
#include "driving/monitor/model.h"
#include "driving/scoring/replay.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;

// --- AUROC / AUPRC / alarm thresholds, by hand ---------------------------

// Scores 0.9 0.8 0.8 0.3 0.1, labels 1 0 1 0 0 (P = 2, N = 3).
// AUROC: the positive 0.9 beats all three negatives (3), the positive 0.8
// ties the negative 0.8 (1/2) and beats 0.3 and 0.1 (2): 5.5 / 6.
// AUPRC: threshold 0.9 recalls 1/2 at precision 1; threshold 0.8 (two rows,
// one tie group) recalls 2/2 at precision 2/3: 1/2 · 1 + 1/2 · 2/3 = 5/6.
TEST(MonitorMeasuresTest, AurocAndAuprcWithTiesByHand) {
  const std::vector<double> s{0.9, 0.8, 0.8, 0.3, 0.1};
  const std::vector<int> y{1, 0, 1, 0, 0};
  EXPECT_NEAR(Auroc(s, y), 5.5 / 6.0, 1e-15);
  EXPECT_NEAR(Auprc(s, y), 5.0 / 6.0, 1e-15);
}

TEST(MonitorMeasuresTest, AllTiedIsChanceAndTheBaseRate) {
  const std::vector<double> s(5, 0.4);
  const std::vector<int> y{1, 0, 1, 0, 0};
  EXPECT_DOUBLE_EQ(Auroc(s, y), 0.5);
  EXPECT_DOUBLE_EQ(Auprc(s, y), 0.4);  // one threshold: recall 1 at precision 2/5
}

TEST(MonitorMeasuresTest, PerfectReversedAndDegenerate) {
  const std::vector<int> y{0, 1};
  EXPECT_EQ(Auroc(std::vector<double>{1, 2}, y), 1.0);
  EXPECT_EQ(Auprc(std::vector<double>{1, 2}, y), 1.0);
  EXPECT_EQ(Auroc(std::vector<double>{2, 1}, y), 0.0);
  // Reversed: the positive comes second, recall 1 at precision 1/2.
  EXPECT_EQ(Auprc(std::vector<double>{2, 1}, y), 0.5);
  // -inf (a score without a value) ranks below everything.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Auroc(std::vector<double>{-inf, 0.0}, y), 1.0);
  EXPECT_TRUE(std::isnan(Auroc(std::vector<double>{1, 2}, std::vector<int>{1, 1})));
  EXPECT_TRUE(std::isnan(Auprc(std::vector<double>{1, 2}, std::vector<int>{0, 0})));
  EXPECT_THROW(Auroc(std::vector<double>{std::nan(""), 1}, y), InvalidInput);
  EXPECT_THROW(Auroc(std::vector<double>{1}, y), InvalidInput);
}

TEST(MonitorMeasuresTest, AlarmThresholdKeepsTheFalsePositiveRateAndNeverSplitsTies) {
  std::vector<double> neg;
  for (int i = 1; i <= 10; ++i) neg.push_back(0.1 * i);
  EXPECT_DOUBLE_EQ(AlarmThresholdAtFpr(neg, 0.2), 0.9);   // fires 0.9 and 1.0
  EXPECT_DOUBLE_EQ(AlarmThresholdAtFpr(neg, 0.25), 0.9);  // floor(2.5) = 2
  EXPECT_GT(AlarmThresholdAtFpr(neg, 0.0), 1.0);          // fires none
  EXPECT_DOUBLE_EQ(AlarmThresholdAtFpr(neg, 1.0), 0.1);   // fires all
  // Three tied at 1 across a cut of 2: none of them may fire.
  const std::vector<double> tied{1, 1, 1, 0.5, 0.4, 0.3, 0.2, 0.1, 0, 0};
  EXPECT_GT(AlarmThresholdAtFpr(tied, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(AlarmThresholdAtFpr(tied, 0.4), 0.5);  // the three and 0.5
  EXPECT_THROW(AlarmThresholdAtFpr({}, 0.1), InvalidInput);
  EXPECT_THROW(AlarmThresholdAtFpr(neg, 1.5), InvalidInput);
}

// --- logistic regression -------------------------------------------------

TEST(LogisticFitTest, DefaultsAreValidAndBadOptionsNameThemselves) {
  EXPECT_EQ(LogisticOptions{}.Validate(), "");
  LogisticOptions o;
  o.l2 = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("l2 = -1"));
  o = {};
  o.max_iterations = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("max_iterations = 0"));
  EXPECT_THROW(LogisticFit({{1.0}, {2.0}}, {1, 1}, LogisticOptions{}), InvalidInput);
}

// y ~ Bernoulli(σ(0.5 + 2 x1 - x2 + 0 x3)), 20 000 rows, no penalty: the
// fit recovers the coefficients on the raw scale (weight / scale).
TEST(LogisticFitTest, RecoversKnownWeightsOnNoisyData) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(1.0, 2.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  for (int i = 0; i < 20000; ++i) {
    const double a = normal(rng), b = normal(rng), c = normal(rng);
    const double p = 1.0 / (1.0 + std::exp(-(0.5 + 2 * a - b)));
    x.push_back({a, b, c});
    y.push_back(unit(rng) < p ? 1 : 0);
  }
  LogisticOptions o;
  o.l2 = 0.0;
  LogisticSummary s;
  const LogisticModel m = LogisticFit(x, y, o, &s);
  EXPECT_TRUE(s.converged);
  const double true_w[3] = {2.0, -1.0, 0.0};
  double intercept = m.intercept;
  for (int f = 0; f < 3; ++f) {
    EXPECT_NEAR(m.means[f], 1.0, 0.05);
    EXPECT_NEAR(m.scales[f], 2.0, 0.05);
    EXPECT_NEAR(m.weights[f] / m.scales[f], true_w[f], 0.08) << "feature " << f;
    intercept -= m.weights[f] / m.scales[f] * m.means[f];
  }
  EXPECT_NEAR(intercept, 0.5, 0.1);
}

// Separable data: without a penalty the weights would run away; with L2 the
// fit converges to finite weights that classify every row.
TEST(LogisticFitTest, SeparableDataConvergesWithThePenalty) {
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  for (int i = -10; i <= 10; ++i) {
    if (i == 0) continue;
    x.push_back({static_cast<double>(i), std::nan("")});  // the second never has a value
    y.push_back(i > 0 ? 1 : 0);
  }
  LogisticSummary s;
  const LogisticModel m = LogisticFit(x, y, LogisticOptions{}, &s);
  EXPECT_TRUE(s.converged);
  EXPECT_GT(m.weights[0], 1.0);
  EXPECT_TRUE(std::isfinite(m.weights[0]));
  EXPECT_EQ(m.weights[1], 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_EQ(m.Predict(x[i]) > 0.5, y[i] == 1) << i;
}

// --- features of a hand-built log ----------------------------------------

// Ego 4 x 2 m at the origin (10 m/s, heading 0) for 30 steps; H = 10,
// dt = 0.1 s. Candidates: 0 "go" (1 m a step: R = 0.15), 1 "stay" (R = 0);
// "stay" is executed. One human a1, 4 x 2 m, at (0, 20) at step 0, at
// (0, 21) for steps 1..15 and at (0, 23) after (the future of replan 2).
// Every replan predicts the same two modes for a1: mode 0 (p = 0.75) stays
// at (0, 20), mode 1 (p = 0.25) moves 1 m a step along +x from x = 0.
// Replans at steps 0, 10, 15. The human is 18 m from the ego's lane: the
// collision term is σ(-72) ≈ 5e-32, negligible.
Deployment TinyLog() {
  Deployment d;
  d.scene = "tiny";
  d.dt_s = 0.1;
  d.reward = {"tpp", {}};
  Agent ego{"ego", "vehicle", {4.0, 2.0}, true, {}, {}};
  Agent a1{"a1", "vehicle", {4.0, 2.0}, false, {}, {}};
  for (int s = 0; s < 30; ++s) {
    ego.rows.push_back({0, 0, 0, 10}), ego.observed.push_back(1);
    const double y = s == 0 ? 20.0 : s <= 15 ? 21.0 : 23.0;
    a1.rows.push_back({0, y, 0, 0}), a1.observed.push_back(1);
  }
  d.agents = {ego, a1};
  for (int step : {0, 10, 15}) {
    Replan r;
    r.step = step;
    r.num_candidates = 2;
    r.horizon = 10;
    for (int h = 1; h <= 10; ++h) r.candidates.push_back({1.0 * h, 0, 0, 10});
    for (int h = 1; h <= 10; ++h) r.candidates.push_back({0, 0, 0, 10});
    r.executed = 1;
    HumanPrediction p;
    p.agent = 1;
    p.num_modes = 2;
    p.horizon = 10;
    p.probs = {0.75, 0.25};
    for (int h = 1; h <= 10; ++h) p.modes.push_back({0, 20});
    for (int h = 1; h <= 10; ++h) p.modes.push_back({1.0 * h, 20});
    r.predictions = {p};
    r.predicted_rewards = std::vector<double>{0.0, 0.0, -0.1, 0.2};
    d.replans.push_back(r);
  }
  ValidateDeployment(d, "tiny");
  return d;
}

std::vector<double> FeaturesOf(const Deployment& d, std::size_t replan) {
  FeatureOptions o;
  o.precision = RewardPrecision::kReference;
  const auto reward = CreateSceneReward(d);
  const LaneLocator lanes(d.map);
  return ReplanFeatures(d, replan, *reward, lanes, o);
}

double Feature(const std::vector<double>& f, const std::string& name) {
  const int i = MonitorFeatureIndex(name);
  EXPECT_GE(i, 0) << name;
  return f[i];
}

TEST(MonitorFeaturesTest, NamesAreUniqueAndIndexed) {
  const auto& names = MonitorFeatureNames();
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(MonitorFeatureIndex(names[i]), int(i));
  EXPECT_EQ(MonitorFeatureIndex("no_such"), -1);
  EXPECT_EQ(FeatureOptions{}.Validate(), "");
}

TEST(MonitorFeaturesTest, HandWorkedFirstReplan) {
  const std::vector<double> f = FeaturesOf(TinyLog(), 0);
  ASSERT_EQ(f.size(), MonitorFeatureNames().size());
  const double p_go = 1.0 / (1.0 + std::exp(-0.15));
  EXPECT_NEAR(Feature(f, "cand_reward_std"), 0.075, 1e-12);  // |0.15 - 0| / 2
  EXPECT_NEAR(Feature(f, "pred_regret"), 0.15, 1e-12);
  EXPECT_NEAR(Feature(f, "pred_p_exec"), 1 - p_go, 1e-12);
  EXPECT_NEAR(Feature(f, "pred_grm"), 2 * p_go - 1, 1e-12);
  // -(0.75 ln 0.75 + 0.25 ln 0.25)
  EXPECT_NEAR(Feature(f, "mode_entropy"), 0.5623351446188083, 1e-12);
  // Endpoints (0, 20) and (10, 20): mean (2.5, 20), variance
  // 0.75 · 2.5² + 0.25 · 7.5² = 18.75.
  EXPECT_NEAR(Feature(f, "endpoint_spread_m"), std::sqrt(18.75), 1e-12);
  // Both boxes heading 0, centres 20 m apart across: 20 - 1 - 1 = 18 m.
  EXPECT_NEAR(Feature(f, "min_gap_m"), 18.0, 1e-12);
  EXPECT_NEAR(Feature(f, "min_gap_likely_m"), 18.0, 1e-12);
  EXPECT_NEAR(Feature(f, "ttc_s"), 1.0, 1e-12);  // no contact: H dt_s
  // predicted_rewards 0, 0, -0.1, 0.2: mean 0.025, variance 0.0475 / 4.
  EXPECT_NEAR(Feature(f, "predicted_reward_mean"), 0.025, 1e-15);
  EXPECT_NEAR(Feature(f, "predicted_reward_std"), std::sqrt(0.011875), 1e-15);
  EXPECT_TRUE(std::isnan(Feature(f, "runtime_ade_m")));  // nothing has elapsed yet
  EXPECT_TRUE(std::isnan(Feature(f, "recent_ade_m")));
  EXPECT_EQ(Feature(f, "ego_speed_mps"), 10.0);
  EXPECT_EQ(Feature(f, "humans"), 1.0);
}

// At step 15: replan 0's horizon (steps 1..10, the human at (0, 21), the
// most likely mode at (0, 20)) has elapsed: runtime ADE 1 m. Replan 1's
// (steps 11..20) has not; its rows known by step 15 (11..15, at (0, 21))
// give the recent ADE: also 1 m. Its hindsight ADE uses steps 16..20 too.
TEST(MonitorFeaturesTest, AdeKnownAtRuntimeUsesOnlyWhatHasHappened) {
  const Deployment d = TinyLog();
  const std::vector<double> f1 = FeaturesOf(d, 1);
  EXPECT_NEAR(Feature(f1, "runtime_ade_m"), 1.0, 1e-12);  // replan 0: 10 + 0 <= 10
  EXPECT_NEAR(Feature(f1, "recent_ade_m"), 1.0, 1e-12);
  const std::vector<double> f2 = FeaturesOf(d, 2);
  EXPECT_NEAR(Feature(f2, "runtime_ade_m"), 1.0, 1e-12);
  EXPECT_NEAR(Feature(f2, "recent_ade_m"), 1.0, 1e-12);
  // Hindsight: replan 1 over steps 11..20 = 5 rows at 1 m and 5 at 3 m.
  EXPECT_NEAR(ReplanDisplacement(d, d.replans[1], 1)->ade_m, 2.0, 1e-12);
}

// Whatever happens after a replan's step, its features stay the same; the
// hindsight label (GRM) and ADE do change.
TEST(MonitorFeaturesTest, NoFutureLeak) {
  const Deployment d = TinyLog();
  for (std::size_t k = 0; k < d.replans.size(); ++k) {
    Deployment changed = d;
    const std::int64_t t = d.replans[k].step;
    for (Agent& a : changed.agents)
      for (std::size_t s = static_cast<std::size_t>(t) + 1; s < a.rows.size(); ++s)
        a.rows[s] = {a.rows[s].x_m + 0.5, -a.rows[s].y_m * 0.01, 1.0, 3.0};
    changed.agents[1].observed[std::min<std::size_t>(t + 3, 29)] = 0;
    const std::vector<double> before = FeaturesOf(d, k), after = FeaturesOf(changed, k);
    for (std::size_t i = 0; i < before.size(); ++i) {
      if (std::isnan(before[i]))
        EXPECT_TRUE(std::isnan(after[i])) << MonitorFeatureNames()[i];
      else
        EXPECT_EQ(before[i], after[i]) << "replan " << k << " " << MonitorFeatureNames()[i];
    }
    // The human now ends up next to the ego's lane: the hindsight replay sees it.
    EXPECT_NE(ReplanDisplacement(d, d.replans[k], 1)->ade_m,
              ReplanDisplacement(changed, d.replans[k], 1)->ade_m);
  }
}

TEST(MonitorFeaturesTest, ReplanWithoutPredictions) {
  Deployment d = TinyLog();
  for (Replan& r : d.replans) r.predictions.clear(), r.predicted_rewards.reset();
  const std::vector<double> f = FeaturesOf(d, 2);
  EXPECT_NEAR(Feature(f, "pred_regret"), 0.15, 1e-12);  // nobody predicted: the rewards alone
  EXPECT_EQ(Feature(f, "humans"), 0.0);
  EXPECT_EQ(Feature(f, "ttc_s"), 1.0);
  for (const char* name : {"mode_entropy", "endpoint_spread_m", "min_gap_m", "min_gap_likely_m",
                           "predicted_reward_std", "runtime_ade_m", "recent_ade_m"})
    EXPECT_TRUE(std::isnan(Feature(f, name))) << name;
}

TEST(MonitorFeaturesTest, FirstCollisionStep) {
  Deployment d = TinyLog();
  EXPECT_EQ(FirstCollisionStep(d), -1);
  d.agents[1].rows[12] = {3.0, 1.0, 0, 0};  // box gap: max(3 - 4, 1 - 2) = -1
  d.agents[1].rows[20] = {0.0, 0.0, 0, 0};
  EXPECT_EQ(FirstCollisionStep(d), 12);
  d.agents[1].observed[12] = 0;
  EXPECT_EQ(FirstCollisionStep(d), 20);
}

// --- model file and evaluation -------------------------------------------

MonitorModel OneFeatureModel() {
  MonitorModel m;
  m.features = {"pred_grm"};
  m.model.means = {0.0};
  m.model.scales = {1.0};
  m.model.weights = {1.0};
  m.model.intercept = 0.0;
  m.grm_threshold = 0.1;
  m.alarm_thresholds = {
      {"monitor", 0.6}, {"trfd_q", 0.5}, {"runtime_ade_m", 1.0}, {"hindsight_ade_m", 1.0}};
  return m;
}

TEST(MonitorModelTest, JsonRoundTripAndErrors) {
  const MonitorModel m = OneFeatureModel();
  const MonitorModel back = MonitorModelFromJson(MonitorModelToJson(m), "m.json");
  EXPECT_EQ(back.features, m.features);
  EXPECT_EQ(back.model.weights, m.model.weights);
  EXPECT_EQ(back.alarm_thresholds, m.alarm_thresholds);
  EXPECT_EQ(back.AlarmThreshold("trfd_q"), 0.5);
  std::string text = MonitorModelToJson(m);
  EXPECT_THROW(MonitorModelFromJson("{}", "m.json"), InvalidInput);
  const std::string bad = std::regex_replace(text, std::regex("pred_grm"), "pred_nothing");
  try {
    MonitorModelFromJson(bad, "m.json");
    ADD_FAILURE() << "an unknown feature parsed";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.json: features: unknown feature \"pred_nothing\""));
  }
}

// Two scenes, dt 0.1 s. Scene 0 collides at step 30; its replans at steps
// 0, 10, 20, 30, 40 have pred_grm 0, 1, 0, 2, 3 and scores σ(pred_grm):
// 0.5, 0.73, 0.5, 0.88, 0.95. The alarm (>= 0.6) first fires at step 10:
// 2 s before the collision. Scene 1 never collides; its replans score 0.5,
// no alarm. Labels (GRM > 0.1): the rows at steps 10 and 30 of scene 0.
TEST(MonitorEvaluationTest, LeadTimeAndMeasuresOnAHandBuiltSet) {
  MonitorDataset data;
  data.feature_names = MonitorFeatureNames();
  data.scenes = {{"s0", 0.1, 30}, {"s1", 0.1, -1}};
  const int g = MonitorFeatureIndex("pred_grm");
  auto row = [&](std::size_t scene, int step, double pred_grm, double grm) {
    MonitorRow r;
    r.scene = scene;
    r.step = step;
    r.features.assign(data.feature_names.size(), std::nan(""));
    r.features[g] = pred_grm;
    r.grm = grm;
    data.rows.push_back(r);
  };
  row(0, 0, 0, 0), row(0, 10, 1, 0.5), row(0, 20, 0, 0), row(0, 30, 2, 0.3), row(0, 40, 3, 0);
  row(1, 0, 0, 0), row(1, 10, 0, 0);
  MonitorEvalOptions o;
  o.bootstrap = 20;
  const MonitorEvaluation e = EvaluateMonitor(data, OneFeatureModel(), o);
  EXPECT_EQ(e.replans, 7u);
  EXPECT_EQ(e.positives, 2u);
  EXPECT_EQ(e.collision_scenes, 1u);
  ASSERT_EQ(e.scores[0].name, "monitor");
  const ScoreEvaluation& s = e.scores[0];
  // Positives 0.73, 0.88; negatives 0.5 (x4), 0.95: each positive beats 4 of 5.
  EXPECT_NEAR(s.auroc, 8.0 / 10.0, 1e-12);
  // 0.95 (neg): nothing; 0.88: recall 1/2 at 1/2; 0.73: recall 1 at 2/3.
  EXPECT_NEAR(s.auprc, 0.5 * 0.5 + 0.5 * 2.0 / 3.0, 1e-12);
  EXPECT_EQ(s.warned, 1u);
  EXPECT_NEAR(s.median_lead_s, 2.0, 1e-12);
  EXPECT_EQ(s.false_alarm_scenes, 0.0);
  EXPECT_NEAR(s.recall, 1.0, 1e-12);
  EXPECT_NEAR(s.alarm_rate, 0.2, 1e-12);  // the 0.95 of 5 negatives
  EXPECT_LE(s.auroc_lo, s.auroc_hi);
  // TRFD has no value anywhere (-inf): chance, never fires.
  EXPECT_EQ(e.scores[1].auroc, 0.5);
  EXPECT_EQ(e.scores[1].warned, 0u);
  const MonitorEvaluation back = MonitorEvaluationFromJson(MonitorEvaluationToJson(e), "eval.json");
  EXPECT_EQ(back.scores.size(), e.scores.size());
  EXPECT_EQ(back.scores[0].auroc, s.auroc);
  EXPECT_TRUE(std::isnan(back.scores[1].median_lead_s));
  EXPECT_EQ(back.importances, e.importances);
  // A count that is not a whole number is refused, naming the field.
  std::string bad = MonitorEvaluationToJson(e);
  bad.replace(bad.find("\"replans\": 7"), 12, "\"replans\": -1");
  EXPECT_THAT([&] { MonitorEvaluationFromJson(bad, "eval.json"); },
              ::testing::ThrowsMessage<InvalidInput>(
                  HasSubstr("eval.json: replans: must be a whole number")));
}

TEST(MonitorTrainTest, OptionsAndAStoreWithoutPredictions) {
  EXPECT_EQ(MonitorTrainOptions{}.Validate(), "");
  MonitorTrainOptions o;
  o.grm_threshold = 1.0;
  EXPECT_THAT(o.Validate(), HasSubstr("grm_threshold = 1"));
  o = {};
  o.features = {"nope"};
  EXPECT_THAT(o.Validate(), HasSubstr("features = nope: unknown feature"));
  MonitorDataset data;
  data.feature_names = MonitorFeatureNames();
  data.scenes = {{"s0", 0.1, -1}};
  data.rows.resize(2);
  data.replans_without_predictions = 2;
  for (MonitorRow& r : data.rows) r.features.assign(data.feature_names.size(), 0.0);
  EXPECT_THROW(TrainMonitor(data, {}, 1.0, "x.db"), InvalidInput);
}

}  // namespace
}  // namespace hindsight
