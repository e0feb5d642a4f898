// The perception-failure study (perception_study.h): hand-worked regrets on
// constant samplers, the four deployments with the perception-rules
// demonstrator, seed replay, the tables and the figure.
#include "perception/study.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "core/test/error_of.h"
#include "driving/io/score_files.h"
#include "generative/sampler_registry.h"
#include "perception/figure.h"
#include "perception/register.h"
#include "socialnav/world/register.h"

namespace hindsight::perception {
namespace {

using ::hindsight::testing::ErrorOf;
using perception::PerceptionWorld;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

// [S, T, 1] heading samples: sample s holds headings[s] (T values each).
JointActionSamples Headings(const std::vector<std::vector<double>>& headings) {
  JointActionSamples j;
  j.num_samples = static_cast<int>(headings.size());
  j.horizon = static_cast<int>(headings.front().size());
  j.robot_dims = {{"robot_heading_rad", true}};
  for (const auto& h : headings) j.values.insert(j.values.end(), h.begin(), h.end());
  return j;
}

// S samples that all hold `value` at each of T steps.
JointActionSamples Constant(int samples, int horizon, double value) {
  return Headings(std::vector<std::vector<double>>(samples, std::vector<double>(horizon, value)));
}

GeneralizedRegretOptions FixedBandwidth(double h_rad) {
  GeneralizedRegretOptions o;
  o.kde.bandwidth_rule = BandwidthRule::kFixed;
  o.kde.fixed_bandwidths = {h_rad};
  return o;
}

// A sampler whose samples, for a bit, cycle through a fixed list of heading
// trajectories (no randomness); the dims and horizon can be broken on purpose.
class ListSampler : public JointSampler {
 public:
  using Lists = std::function<std::vector<std::vector<double>>(bool bit)>;
  explicit ListSampler(Lists lists, int horizon = 8,
                       std::vector<ActionDim> robot = {{"robot_heading_rad", true}},
                       std::vector<ActionDim> human = {})
      : lists_(std::move(lists)),
        horizon_(horizon),
        robot_(std::move(robot)),
        human_(std::move(human)) {}
  std::string name() const override { return "list"; }
  int horizon() const override { return horizon_; }
  std::vector<ActionDim> robot_dims() const override { return robot_; }
  std::vector<ActionDim> human_dims() const override { return human_; }

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples, Rng&) const override {
    const std::vector<std::vector<double>> list = lists_(context.Get("sensor_bit") == 1.0);
    std::vector<std::vector<double>> rows;
    for (int s = 0; s < num_samples; ++s) rows.push_back(list[s % list.size()]);
    return Headings(rows);
  }

 private:
  Lists lists_;
  int horizon_;
  std::vector<ActionDim> robot_, human_;
};

// The noise-free demonstrator: bit b drives exactly the nominal path to its goal.
ListSampler NominalSampler() {
  return ListSampler([](bool bit) {
    static const PerceptionWorld world;
    return std::vector<std::vector<double>>{world.NominalHeadings(PerceptionWorld::GoalFor(bit))};
  });
}

std::shared_ptr<const JointSampler> PerceptionRules() {
  RegisterRuleSamplers();
  return MakeSampler("perception-rules");
}

// ---------------------------------------------------------------------------
// Options.

TEST(PerceptionStudyOptionsTest, DefaultsAreValidAndDesignSection3) {
  const PerceptionStudyOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.samples, 500);
  EXPECT_EQ(o.regret.box_half_width, 0.1);
  EXPECT_EQ(o.regret.kde.bandwidth_rule, BandwidthRule::kScott);
  EXPECT_EQ(o.regret.likelihood, RegretLikelihood::kBoxProbability);
  EXPECT_EQ(PerceptionFigureOptions().Validate(), "");
}

TEST(PerceptionStudyOptionsTest, ValidateNamesTheBrokenField) {
  auto why = [](const std::function<void(PerceptionStudyOptions&)>& edit) {
    PerceptionStudyOptions o;
    edit(o);
    return o.Validate();
  };
  EXPECT_THAT(why([](auto& o) { o.samples = 0; }), HasSubstr("samples = 0"));
  EXPECT_THAT(why([](auto& o) { o.regret.box_half_width = -1; }),
              HasSubstr("regret.box_half_width"));
  EXPECT_THAT(why([](auto& o) {
                o.regret.box_half_widths = {0.1, 0.1};
              }),
              HasSubstr("box_half_widths has 2 values"));
  EXPECT_THAT(why([](auto& o) {
                o.regret.kde.bandwidth_rule = BandwidthRule::kFixed;
                o.regret.kde.fixed_bandwidths = {0.1, 0.2};
              }),
              HasSubstr("fixed_bandwidths has 2 values"));
  EXPECT_THAT(why([](auto& o) { o.world.dt_s = 0; }), HasSubstr("world.dt_s = 0"));
  EXPECT_THAT(why([](auto& o) { o.expected_high_min = 0.01; }),
              HasSubstr("expected_high_min = 0.01: must be finite and > expected_low_max = 0.05"));
  EXPECT_THAT(why([](auto& o) { o.threads = -1; }), HasSubstr("threads = -1"));
  PerceptionStudyOptions bad;
  bad.samples = -3;
  EXPECT_THAT(ErrorOf([&] { RunPerceptionStudy(NominalSampler(), bad); }),
              HasSubstr("PerceptionStudyOptions.samples = -3"));
}

// ---------------------------------------------------------------------------
// PerceptionRegret, worked by hand.

TEST(PerceptionRegretTest, IsZeroWhenTheExecutedMeanIsTheTruth) {
  const GeneralizedRegretResult r = PerceptionRegret(Constant(5, 4, 0.3), Constant(7, 4, 0.3));
  ASSERT_EQ(r.steps.size(), 4u);
  EXPECT_EQ(r.num_candidates, 7);
  for (const GeneralizedRegretStep& s : r.steps) {
    EXPECT_EQ(s.grm, 0.0);
    EXPECT_EQ(s.best, kExecutedIsBest);
  }
  EXPECT_EQ(r.avg, 0.0);
  EXPECT_EQ(r.wst, 0.0);
}

TEST(PerceptionRegretTest, DisjointExecutionScoresTheBestBoxProbability) {
  // Truth: 3 of 5 samples at 0 rad, 2 at 1 rad; a bandwidth of 0.01 rad makes
  // the kernels boxes of mass 1 within ±0.1 (Φ(10) − Φ(−10) = 1 − 2e-23).
  // The best candidate (sample 0, at 0) has P = 3/5; an execution at −1 rad
  // (far from both) has P = 0, so GRM = 3/5 at every step.
  const JointActionSamples truth = Headings({{0, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 0}});
  const GeneralizedRegretResult far =
      PerceptionRegret(Constant(3, 2, -1.0), truth, FixedBandwidth(0.01));
  for (const GeneralizedRegretStep& s : far.steps) {
    EXPECT_NEAR(s.best_likelihood, 0.6, 1e-15);
    EXPECT_NEAR(s.exec_likelihood, 0.0, 1e-15);
    EXPECT_NEAR(s.grm, 0.6, 1e-15);
    EXPECT_EQ(s.best, 0);
  }
  EXPECT_NEAR(far.avg, 0.6, 1e-15);
  // Executing the minority mode (1 rad, P = 2/5): GRM = 3/5 − 2/5.
  const GeneralizedRegretResult minority =
      PerceptionRegret(Constant(3, 2, 1.0), truth, FixedBandwidth(0.01));
  EXPECT_NEAR(minority.avg, 0.2, 1e-15);
  EXPECT_NEAR(minority.wst, 0.2, 1e-15);
}

TEST(PerceptionRegretTest, GoldenValueWithAFixedBandwidth) {
  // Truth all at 0, h = δ = 0.1: the best box is [−0.1, 0.1], P = Φ(1) − Φ(−1)
  // = 0.682689492137086; the execution at 0.1 has P = Φ(2) − Φ(0) =
  // 0.477249868051821; GRM = 0.205439624085265.
  const GeneralizedRegretResult r =
      PerceptionRegret(Constant(4, 3, 0.1), Constant(6, 3, 0.0), FixedBandwidth(0.1));
  for (const GeneralizedRegretStep& s : r.steps) {
    EXPECT_NEAR(s.best_likelihood, 0.682689492137086, 1e-14);
    EXPECT_NEAR(s.exec_likelihood, 0.477249868051821, 1e-14);
  }
  EXPECT_NEAR(r.avg, 0.205439624085265, 1e-14);
}

TEST(PerceptionRegretTest, TheExecutedMeanIsCircular) {
  // Reading samples at ±(π − 0.05) average to π (an arithmetic mean would say
  // 0); the truth at −π is the same heading: no regret.
  const JointActionSamples reading = Headings({{kPi - 0.05}, {-kPi + 0.05}});
  EXPECT_NEAR(PerceptionRegret(reading, Constant(3, 1, -kPi), FixedBandwidth(0.01)).avg, 0.0,
              1e-12);
  EXPECT_NEAR(PerceptionRegret(reading, Constant(3, 1, 0.0), FixedBandwidth(0.01)).avg, 1.0, 1e-12);
}

TEST(PerceptionRegretTest, RejectsHumanDimsAndMismatchedShapes) {
  JointActionSamples with_human = Constant(2, 3, 0.0);
  with_human.human_dims = {{"human_heading_rad", true}};
  with_human.values.assign(12, 0.0);
  EXPECT_THAT(ErrorOf([&] { PerceptionRegret(with_human, Constant(2, 3, 0.0)); }),
              HasSubstr("reading samples have human dims [human_heading_rad (angle)]"));
  EXPECT_THAT(ErrorOf([&] { PerceptionRegret(Constant(2, 3, 0.0), Constant(2, 4, 0.0)); }),
              HasSubstr("reading samples have horizon 3, truth samples 4"));
  JointActionSamples linear = Constant(2, 3, 0.0);
  linear.robot_dims[0].is_angle = false;
  EXPECT_THAT(
      ErrorOf([&] { PerceptionRegret(linear, Constant(2, 3, 0.0)); }),
      HasSubstr("robot dims [robot_heading_rad], truth samples [robot_heading_rad (angle)]"));
  JointActionSamples broken = Constant(2, 3, 0.0);
  broken.values.pop_back();
  EXPECT_THAT(ErrorOf([&] { PerceptionRegret(Constant(2, 3, 0.0), broken); }),
              HasSubstr("truth samples: values.size() = 5"));
}

// ---------------------------------------------------------------------------
// The study.

TEST(PerceptionStudyTest, NoiseFreeDemonstratorGivesZeroOrFullRegretAndTheOutcomes) {
  // Samples equal the nominal path of their bit: Scott's σ = 0 gives kernels
  // of 1e-6 rad, so P(box) is 1 at the truth's path and 0 at the other path
  // (their headings differ by more than δ = 0.1 at every step): GRM_t = 0
  // when the sensor is right and 1 when it is wrong.
  const PerceptionWorld world;
  for (int t = 0; t < world.num_steps(); ++t)
    ASSERT_GT(std::abs(world.NominalHeadings(0)[t] - world.NominalHeadings(1)[t]), 0.2) << t;
  PerceptionStudyOptions o;
  o.samples = 20;
  const PerceptionStudyResult r = RunPerceptionStudy(NominalSampler(), o);
  ASSERT_EQ(r.conditions.size(), 4u);
  EXPECT_EQ(r.planner, "list");
  struct Expected {
    const char* name;
    double grm;
    int goal;
    bool collides;
  };
  const Expected expected[] = {{"obstacle_present/sensor_right", 0.0, 1, false},
                               {"obstacle_present/sensor_wrong", 1.0, 0, true},
                               {"obstacle_absent/sensor_right", 0.0, 0, false},
                               {"obstacle_absent/sensor_wrong", 1.0, 1, false}};
  for (int i = 0; i < 4; ++i) {
    const PerceptionConditionResult& c = r.conditions[i];
    EXPECT_EQ(c.condition.Name(), expected[i].name);
    EXPECT_EQ(c.regret.avg, expected[i].grm) << expected[i].name;
    EXPECT_EQ(c.regret.wst, expected[i].grm) << expected[i].name;
    for (const GeneralizedRegretStep& s : c.regret.steps) EXPECT_EQ(s.grm, expected[i].grm);
    EXPECT_EQ(c.executed_goal, expected[i].goal) << expected[i].name;
    EXPECT_EQ(c.collides, expected[i].collides) << expected[i].name;
    EXPECT_TRUE(c.as_expected) << expected[i].name;
    EXPECT_EQ(c.reading_samples.num_samples, 20);
    EXPECT_EQ(c.truth_samples.num_samples, 20);
  }
  // The clear path runs through the obstacle's centre.
  EXPECT_NEAR(r.conditions[1].obstacle_clearance_m, 0.0, 1e-12);
  EXPECT_TRUE(r.all_as_expected());
}

TEST(PerceptionStudyTest, PerceptionRulesRegretIsLowWhenTheSensorIsRightAndHighWhenWrong) {
  const PerceptionStudyResult r = RunPerceptionStudy(*PerceptionRules());
  EXPECT_EQ(r.planner, "perception_rules");
  for (const PerceptionConditionResult& c : r.conditions) {
    SCOPED_TRACE(c.condition.Name());
    EXPECT_EQ(c.reading_samples.num_samples, 500);
    EXPECT_EQ(c.truth_samples.num_samples, 500);
    EXPECT_EQ(c.regret.num_candidates, 500);
    EXPECT_EQ(c.executed_goal, PerceptionWorld::GoalFor(c.condition.SensorReading()));
    EXPECT_EQ(c.collides, c.condition.obstacle_present && !c.condition.sensor_correct);
    if (c.condition.sensor_correct) {
      EXPECT_LT(c.regret.avg, 0.05);
    } else {
      EXPECT_GT(c.regret.avg, 0.5);
      // The executed mean lies far from every truth sample: its likelihood
      // underflows and GRM_t is the best candidate's box probability.
      for (const GeneralizedRegretStep& s : c.regret.steps) {
        EXPECT_LT(s.exec_likelihood, 1e-60);
        EXPECT_EQ(s.grm, s.best_likelihood);
        EXPECT_GE(s.best, 0);
      }
    }
    EXPECT_TRUE(c.as_expected);
  }
  // Measured (seed 0): 0.0019, 0.9201, 0.0006, 0.9029 (docs/perception.md).
  EXPECT_NEAR(r.conditions[1].regret.avg, 0.9201, 5e-5);
}

TEST(PerceptionStudyTest, ReplaysBitForBitFromTheSeedWhateverTheThreads) {
  const auto sampler = PerceptionRules();
  PerceptionStudyOptions o;
  o.samples = 100;
  o.seed = 7;
  const PerceptionStudyResult a = RunPerceptionStudy(*sampler, o);
  o.threads = 4;
  const PerceptionStudyResult b = RunPerceptionStudy(*sampler, o);
  o.seed = 8;
  const PerceptionStudyResult c = RunPerceptionStudy(*sampler, o);
  EXPECT_EQ(PerceptionScoreTable(a).values, PerceptionScoreTable(b).values);
  EXPECT_EQ(PerceptionStepTable(a).values, PerceptionStepTable(b).values);
  EXPECT_NE(PerceptionStepTable(a).values, PerceptionStepTable(c).values);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.conditions[i].reading_samples.values, b.conditions[i].reading_samples.values);
    EXPECT_EQ(a.conditions[i].truth_samples.values, b.conditions[i].truth_samples.values);
    EXPECT_NE(a.conditions[i].truth_samples.values, c.conditions[i].truth_samples.values);
  }
  // Independent streams: a sensor-right deployment does not execute the mean
  // of the very samples it is scored against.
  EXPECT_NE(a.conditions[0].reading_samples.values, a.conditions[0].truth_samples.values);
  EXPECT_EQ(RenderPerceptionFigure(a), RenderPerceptionFigure(b));
}

TEST(PerceptionStudyTest, TheLogDensityAlternativeRanksTheConditionsTheSameWay) {
  PerceptionStudyOptions o;
  o.samples = 200;
  o.regret.likelihood = RegretLikelihood::kLogDensity;
  o.expected_low_max = 1.0;
  o.expected_high_min = 5.0;
  const PerceptionStudyResult r = RunPerceptionStudy(*PerceptionRules(), o);
  for (const PerceptionConditionResult& c : r.conditions) {
    SCOPED_TRACE(c.condition.Name());
    EXPECT_TRUE(c.as_expected) << c.regret.avg;
  }
  EXPECT_THAT(PerceptionScoreTable(r).params.source, HasSubstr("likelihood=logpdf"));
}

TEST(PerceptionStudyTest, RejectsPlannersOfTheWrongShape) {
  socialnav::RegisterRuleSamplers();
  RegisterRuleSamplers();
  EXPECT_THAT(ErrorOf([] { RunPerceptionStudy(*MakeSampler("socialnav-rules")); }),
              HasSubstr("perception study: planner \"socialnav_rules\": human dims"));
  auto one = [](bool) { return std::vector<std::vector<double>>{std::vector<double>(8, 0.0)}; };
  EXPECT_THAT(CheckPerceptionPlanner(ListSampler(one, 8, {{"turn_rate_radps", false}}), 8),
              HasSubstr("robot dims [turn_rate_radps]: expected [robot_heading_rad (angle)]"));
  EXPECT_THAT(CheckPerceptionPlanner(ListSampler(one, 8, {{"robot_heading_rad", false}}), 8),
              HasSubstr("expected [robot_heading_rad (angle)]"));
  EXPECT_THAT(
      CheckPerceptionPlanner(ListSampler(one, 6), 8),
      HasSubstr("planner \"list\": horizon 6: expected the perception world's num_steps = 8"));
  EXPECT_EQ(CheckPerceptionPlanner(ListSampler(one), 8), "");
}

// ---------------------------------------------------------------------------
// Tables.

TEST(PerceptionStudyTest, ScoreAndStepTablesFollowTheScoreFileConventions) {
  PerceptionStudyOptions o;
  o.samples = 20;
  o.seed = 3;
  const PerceptionStudyResult r = RunPerceptionStudy(NominalSampler(), o);
  const ScoreTable t = PerceptionScoreTable(r);
  EXPECT_EQ(t.columns, (std::vector<std::string>{"grm_avg", "grm_wst", "executed_goal", "collides",
                                                 "sensor_reading", "true_reading", "as_expected"}));
  EXPECT_EQ(t.scenes, (std::vector<std::string>{
                          "obstacle_present/sensor_right", "obstacle_present/sensor_wrong",
                          "obstacle_absent/sensor_right", "obstacle_absent/sensor_wrong"}));
  // obstacle_present/sensor_wrong: full regret, to g_1, collides, read 0, truth 1.
  const std::vector<double> row1(t.values.begin() + 7, t.values.begin() + 14);
  EXPECT_EQ(row1, (std::vector<double>{1, 1, 0, 1, 0, 1, 1}));
  EXPECT_EQ(t.params.metrics, "grm");
  EXPECT_EQ(t.params.source,
            "perception planner=list samples=20 seed=3 delta=0.1 bandwidth=scott likelihood=box");
  EXPECT_EQ(ParseScoreTableCsv(ScoreTableToCsv(t), "t.csv"), t);

  const StepTable s = PerceptionStepTable(r);
  ASSERT_EQ(s.scenes.size(), 32u);  // 4 conditions x 8 steps
  EXPECT_EQ(s.columns, (std::vector<std::string>{"grm", "exec_likelihood", "best_likelihood"}));
  EXPECT_EQ(s.scenes[8], "obstacle_present/sensor_wrong");
  EXPECT_EQ(s.replan[9], 1);
  EXPECT_EQ(s.step[9], 1);
  EXPECT_EQ(s.values[9 * 3 + 0], 1.0);  // grm
  EXPECT_EQ(s.values[9 * 3 + 1], 0.0);  // exec_likelihood
  EXPECT_EQ(s.values[9 * 3 + 2], 1.0);  // best_likelihood
  const StepTable back = ParseStepTableCsv(StepTableToCsv(s, t.params), "s.csv", nullptr);
  EXPECT_EQ(back.values, s.values);
  EXPECT_EQ(back.scenes, s.scenes);
}

// ---------------------------------------------------------------------------
// The figure.

// Tag names of `svg` balance (a small well-formedness check: every element is
// closed in order, attributes are quoted).
std::string TagBalanceError(const std::string& svg) {
  std::vector<std::string> open;
  for (std::size_t i = svg.find('<'); i != std::string::npos; i = svg.find('<', i + 1)) {
    const std::size_t end = svg.find('>', i);
    if (end == std::string::npos) return "unterminated tag";
    const std::string tag = svg.substr(i + 1, end - i - 1);
    if (tag.empty()) return "empty tag";
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return "unbalanced quotes in <" + tag;
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return "stray </" + tag.substr(1) + ">";
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find(' ')));
    }
  }
  return open.empty() ? "" : "unclosed <" + open.back() + ">";
}

int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t i = text.find(needle); i != std::string::npos; i = text.find(needle, i + 1)) ++n;
  return n;
}

TEST(PerceptionFigureTest, FourPanelsWithTheWorldSamplesMeanAndCollision) {
  PerceptionStudyOptions o;
  o.samples = 60;
  const PerceptionStudyResult r = RunPerceptionStudy(*PerceptionRules(), o);
  const std::string svg = RenderPerceptionFigure(r);
  EXPECT_EQ(TagBalanceError(svg), "");
  EXPECT_TRUE(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_TRUE(svg.ends_with("</svg>\n"));
  for (const auto& c : r.conditions)
    EXPECT_EQ(Count(svg, "<g id=\"" + c.condition.Name() + "\">"), 1) << c.condition.Name();
  // Obstacles: filled in the two present panels, dashed in the two absent
  // ones (plus one swatch each in the legend).
  EXPECT_EQ(Count(svg, "<circle class=\"op\""), 3);
  EXPECT_EQ(Count(svg, "<circle class=\"oa\""), 3);
  // 60 samples per set and panel, one executed path per panel.
  EXPECT_EQ(Count(svg, "<path class=\"ts\""), 4 * 60);
  EXPECT_EQ(Count(svg, "<path class=\"rs\""), 4 * 60);
  EXPECT_EQ(Count(svg, "<path class=\"ex\""), 4);
  // The one collision: obstacle present, sensor wrong.
  EXPECT_EQ(Count(svg, "<circle class=\"co\""), 1);
  EXPECT_EQ(Count(svg, ">collision</text>"), 1);
  EXPECT_THAT(svg, HasSubstr("obstacle present, sensor wrong: GRM 0.9"));
  EXPECT_EQ(Count(svg, ">as expected</text>"), 4);

  PerceptionFigureOptions few;
  few.max_drawn_samples = 5;
  const std::string small = RenderPerceptionFigure(r, few);
  EXPECT_EQ(Count(small, "<path class=\"ts\""), 4 * 5);
  EXPECT_EQ(TagBalanceError(small), "");
}

TEST(PerceptionFigureTest, RejectsBadOptionsAndAnIncompleteResult) {
  PerceptionFigureOptions o;
  o.max_drawn_samples = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("max_drawn_samples = -1"));
  o = {};
  o.pixels_per_m = 1;
  EXPECT_THAT(o.Validate(), HasSubstr("pixels_per_m = 1: must be in [10, 400]"));
  EXPECT_THAT(ErrorOf([&] { RenderPerceptionFigure(PerceptionStudyResult{}, o); }),
              HasSubstr("PerceptionFigureOptions.pixels_per_m"));
  EXPECT_THAT(ErrorOf([] { RenderPerceptionFigure(PerceptionStudyResult{}); }),
              HasSubstr("0 conditions: expected the study's 4"));
}

}  // namespace
}  // namespace hindsight::perception
