#include "perception/study.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "core/random.h"

namespace hindsight::perception {
namespace {

using perception::PerceptionCondition;
using perception::PerceptionWorld;

// The one robot dimension of the study.
constexpr const char* kHeadingDim = "robot_heading_rad";

SamplerContext BitContext(bool sensor_bit) {
  SamplerContext c;
  c.Set("sensor_bit", sensor_bit ? 1.0 : 0.0);
  return c;
}

std::string DescribeDims(const std::vector<ActionDim>& dims) {
  std::string out = "[";
  for (std::size_t d = 0; d < dims.size(); ++d)
    out +=
        fmt::format("{}{}{}", d == 0 ? "" : ", ", dims[d].name, dims[d].is_angle ? " (angle)" : "");
  return out + "]";
}

void CheckSamplesForStudy(const JointActionSamples& s, const char* what) {
  if (const std::string why = s.Validate(); !why.empty())
    ThrowInvalid("PerceptionRegret: {} samples: {}", what, why);
  if (s.num_human_dims() != 0)
    ThrowInvalid("PerceptionRegret: {} samples have human dims {}: expected none", what,
                 DescribeDims(s.human_dims));
}

bool SameDims(const std::vector<ActionDim>& a, const std::vector<ActionDim>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t d = 0; d < a.size(); ++d)
    if (a[d].name != b[d].name || a[d].is_angle != b[d].is_angle) return false;
  return true;
}

// Steps 1-4 of the file comment for condition `index`.
PerceptionConditionResult RunCondition(const JointSampler& sampler, const PerceptionWorld& world,
                                       const PerceptionStudyOptions& options, std::size_t index,
                                       const PerceptionCondition& condition) {
  PerceptionConditionResult r;
  r.condition = condition;
  Rng reading_rng(DeriveSeed(options.seed, 2 * index));
  Rng truth_rng(DeriveSeed(options.seed, 2 * index + 1));
  r.reading_samples =
      sampler.Sample(BitContext(condition.SensorReading()), options.samples, reading_rng);
  r.truth_samples = sampler.Sample(BitContext(condition.TrueReading()), options.samples, truth_rng);
  r.regret = PerceptionRegret(r.reading_samples, r.truth_samples, options.regret);
  r.executed = MeanRobotTrajectory(r.reading_samples);
  r.executed_goal = world.ReachedGoal(r.executed.values);
  r.collides = world.Collides(r.executed.values, condition.obstacle_present);
  r.obstacle_clearance_m = world.ObstacleClearance(r.executed.values);
  r.as_expected = condition.sensor_correct ? r.regret.avg <= options.expected_low_max
                                           : r.regret.avg >= options.expected_high_min;
  return r;
}

std::string DescribeBandwidth(const KdeOptions& kde) {
  if (kde.bandwidth_rule == BandwidthRule::kScott) return "scott";
  std::string out = "fixed:";
  for (std::size_t d = 0; d < kde.fixed_bandwidths.size(); ++d)
    out += fmt::format("{}{}", d == 0 ? "" : ",", kde.fixed_bandwidths[d]);
  return out;
}

}  // namespace

PerceptionExpectation DefaultPerceptionExpectation(RegretLikelihood likelihood) {
  if (likelihood == RegretLikelihood::kLogDensity) return {1.0, 5.0};
  return {};
}

std::string PerceptionStudyOptions::Validate() const {
  if (samples < 1) return fmt::format("samples = {}: must be >= 1", samples);
  if (std::string why = regret.Validate(); !why.empty()) return "regret." + why;
  // The study's samples have one dimension: per-dimension lists hold one value.
  if (regret.box_half_widths.size() > 1)
    return fmt::format(
        "regret.box_half_widths has {} values: the perception study's samples have one "
        "dimension ({})",
        regret.box_half_widths.size(), kHeadingDim);
  if (regret.kde.fixed_bandwidths.size() > 1)
    return fmt::format(
        "regret.kde.fixed_bandwidths has {} values: the perception study's samples have one "
        "dimension ({})",
        regret.kde.fixed_bandwidths.size(), kHeadingDim);
  if (std::string why = world.Validate(); !why.empty()) return "world." + why;
  if (!std::isfinite(expected_low_max))
    return fmt::format("expected_low_max = {}: must be finite", expected_low_max);
  if (!std::isfinite(expected_high_min) || !(expected_high_min > expected_low_max))
    return fmt::format("expected_high_min = {}: must be finite and > expected_low_max = {}",
                       expected_high_min, expected_low_max);
  if (threads < 0) return fmt::format("threads = {}: must be >= 0 (0 = all cores)", threads);
  return {};
}

GeneralizedRegretResult PerceptionRegret(const JointActionSamples& reading,
                                         const JointActionSamples& truth,
                                         const GeneralizedRegretOptions& options) {
  CheckSamplesForStudy(reading, "reading");
  CheckSamplesForStudy(truth, "truth");
  if (reading.horizon != truth.horizon)
    ThrowInvalid("PerceptionRegret: reading samples have horizon {}, truth samples {}: must match",
                 reading.horizon, truth.horizon);
  if (!SameDims(reading.robot_dims, truth.robot_dims))
    ThrowInvalid(
        "PerceptionRegret: reading samples have robot dims {}, truth samples {}: must match",
        DescribeDims(reading.robot_dims), DescribeDims(truth.robot_dims));
  const ActionTrajectory no_human{truth.horizon, 0, {}};
  return ComputeGeneralizedRegret(truth, RobotTrajectories(truth), MeanRobotTrajectory(reading),
                                  no_human, options);
}

bool PerceptionStudyResult::all_as_expected() const {
  for (const PerceptionConditionResult& c : conditions)
    if (!c.as_expected) return false;
  return !conditions.empty();
}

std::string CheckPerceptionPlanner(const JointSampler& sampler, int num_steps) {
  const std::vector<ActionDim> robot = sampler.robot_dims();
  const std::vector<ActionDim> human = sampler.human_dims();
  const std::string who = fmt::format("planner \"{}\"", sampler.name());
  if (!human.empty())
    return fmt::format("{}: human dims {}: expected none (the perception study has no human)", who,
                       DescribeDims(human));
  if (robot.size() != 1 || robot[0].name != kHeadingDim || !robot[0].is_angle)
    return fmt::format("{}: robot dims {}: expected [{} (angle)]", who, DescribeDims(robot),
                       kHeadingDim);
  if (sampler.horizon() != num_steps)
    return fmt::format("{}: horizon {}: expected the perception world's num_steps = {}", who,
                       sampler.horizon(), num_steps);
  return {};
}

PerceptionStudyResult RunPerceptionStudy(const JointSampler& sampler,
                                         const PerceptionStudyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("PerceptionStudyOptions.{}", why);
  const PerceptionWorld world(options.world);
  if (const std::string why = CheckPerceptionPlanner(sampler, world.num_steps()); !why.empty())
    ThrowInvalid("perception study: {}", why);

  PerceptionStudyResult result;
  result.planner = sampler.name();
  result.options = options;
  const auto conditions = perception::AllPerceptionConditions();
  result.conditions.resize(conditions.size());
  ParallelFor(conditions.size(), ResolveThreadCount(options.threads),
              [&](std::size_t i, int /*worker*/) {
                result.conditions[i] = RunCondition(sampler, world, options, i, conditions[i]);
              });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

ScoreTable PerceptionScoreTable(const PerceptionStudyResult& result) {
  namespace pc = perception_columns;
  ScoreTable t;
  const PerceptionStudyOptions& o = result.options;
  t.params.metrics = "grm";
  t.params.source = fmt::format(
      "perception planner={} samples={} seed={} delta={} bandwidth={} likelihood={}",
      result.planner, o.samples, o.seed, o.regret.box_half_width, DescribeBandwidth(o.regret.kde),
      o.regret.likelihood == RegretLikelihood::kBoxProbability ? "box" : "logpdf");
  t.columns = {pc::kGrmAvg,        pc::kGrmWst,      pc::kExecutedGoal, pc::kCollides,
               pc::kSensorReading, pc::kTrueReading, pc::kAsExpected};
  for (const PerceptionConditionResult& c : result.conditions) {
    t.scenes.push_back(c.condition.Name());
    const double row[] = {c.regret.avg,
                          c.regret.wst,
                          static_cast<double>(c.executed_goal),
                          c.collides ? 1.0 : 0.0,
                          c.condition.SensorReading() ? 1.0 : 0.0,
                          c.condition.TrueReading() ? 1.0 : 0.0,
                          c.as_expected ? 1.0 : 0.0};
    t.values.insert(t.values.end(), std::begin(row), std::end(row));
  }
  return t;
}

StepTable PerceptionStepTable(const PerceptionStudyResult& result) {
  namespace pc = perception_columns;
  StepTable t;
  t.columns = {pc::kGrm, pc::kExecLikelihood, pc::kBestLikelihood};
  for (const PerceptionConditionResult& c : result.conditions) {
    for (std::size_t s = 0; s < c.regret.steps.size(); ++s) {
      const GeneralizedRegretStep& step = c.regret.steps[s];
      t.scenes.push_back(c.condition.Name());
      t.replan.push_back(static_cast<int>(s));
      t.step.push_back(static_cast<std::int64_t>(s));
      t.values.insert(t.values.end(), {step.grm, step.exec_likelihood, step.best_likelihood});
    }
  }
  return t;
}

}  // namespace hindsight::perception
