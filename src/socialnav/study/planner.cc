#include "socialnav/study/planner.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <bit>

#include "core/error.h"
#include "generative/sampler_registry.h"
#include "socialnav/study/hash.h"

namespace hindsight::socialnav::study {
namespace {

using socialnav::HumanGoal;
using socialnav::SocialNavWorld;

std::string DescribeDims(const std::vector<ActionDim>& dims) {
  std::vector<std::string> names;
  for (const ActionDim& d : dims) names.push_back(d.name + (d.is_angle ? " (angle)" : ""));
  return fmt::format("[{}]", fmt::join(names, ", "));
}

bool IsHeadingDim(const std::vector<ActionDim>& dims, const char* name) {
  return dims.size() == 1 && dims[0].name == name && dims[0].is_angle;
}

void ThrowIfInvalid(const JointActionSamples& samples, const char* what) {
  if (std::string why = samples.Validate(); !why.empty()) ThrowInvalid("{}: samples.{}", what, why);
}

}  // namespace

const SocialNavWorld& StudyWorld() {
  static const SocialNavWorld world;
  return world;
}

std::string CheckPlannerFitsWorld(const JointSampler& sampler, const SocialNavWorld& world) {
  const std::vector<ActionDim> robot = sampler.robot_dims();
  const std::vector<ActionDim> human = sampler.human_dims();
  if (sampler.horizon() == world.num_steps() && IsHeadingDim(robot, kRobotHeadingDim) &&
      IsHeadingDim(human, kHumanHeadingDim))
    return "";
  return fmt::format(
      "horizon = {}, robot dims {}, human dims {}: expected horizon = {}, robot dims [{} "
      "(angle)], human dims [{} (angle)]",
      sampler.horizon(), DescribeDims(robot), DescribeDims(human), world.num_steps(),
      kRobotHeadingDim, kHumanHeadingDim);
}

std::shared_ptr<const JointSampler> MakeSocialNavPlanner(const std::string& spec) {
  std::shared_ptr<const JointSampler> sampler = MakeSampler(spec);
  if (std::string why = CheckPlannerFitsWorld(*sampler, StudyWorld()); !why.empty())
    ThrowInvalid("planner \"{}\" ({}) does not fit the social-navigation world: {}", spec,
                 sampler->name(), why);
  return sampler;
}

JointActionSamples DrawPlannerSamples(const JointSampler& sampler,
                                      const socialnav::SocialNavContext& context, int num_samples,
                                      std::uint64_t sample_seed) {
  Rng rng(sample_seed);
  return sampler.Sample(socialnav::SocialNavRuleSampler::ToSamplerContext(context), num_samples,
                        rng);
}

JointActionSamples RobotOnlySamples(const JointActionSamples& samples) {
  ThrowIfInvalid(samples, "RobotOnlySamples");
  JointActionSamples robot;
  robot.num_samples = samples.num_samples;
  robot.horizon = samples.horizon;
  robot.robot_dims = samples.robot_dims;
  const int dr = samples.num_robot_dims();
  robot.values.reserve(static_cast<std::size_t>(samples.num_samples) * samples.horizon * dr);
  for (int s = 0; s < samples.num_samples; ++s)
    for (int t = 0; t < samples.horizon; ++t) {
      const std::span<const double> row = samples.row(s, t);
      robot.values.insert(robot.values.end(), row.begin(), row.begin() + dr);
    }
  return robot;
}

std::vector<double> RobotPlanLogLikelihoods(const JointActionSamples& samples,
                                            const KdeOptions& kde) {
  const JointActionSamples robot = RobotOnlySamples(samples);
  std::vector<double> log_likelihood(static_cast<std::size_t>(robot.num_samples), 0.0);
  for (int t = 0; t < robot.horizon; ++t) {
    const StepKde step(robot, t, kde);
    for (int s = 0; s < robot.num_samples; ++s)
      log_likelihood[s] += step.LogDensity(robot.row(s, t));
  }
  return log_likelihood;
}

int MostLikelyRobotPlan(const JointActionSamples& samples, const KdeOptions& kde) {
  const std::vector<double> log_likelihood = RobotPlanLogLikelihoods(samples, kde);
  int best = 0;
  for (int s = 1; s < static_cast<int>(log_likelihood.size()); ++s)
    if (log_likelihood[s] > log_likelihood[best]) best = s;
  return best;
}

HumanGoal MostFrequentGoal(const socialnav::HumanGoalProbabilities& fractions) {
  int best = 0;
  for (int g = 1; g < socialnav::kNumHumanGoals; ++g)
    if (fractions[g] > fractions[best]) best = g;
  return static_cast<HumanGoal>(best);
}

HumanGoalPrediction PredictHumanGoal(const JointActionSamples& samples,
                                     const SocialNavWorld& world) {
  ThrowIfInvalid(samples, "PredictHumanGoal");
  if (samples.horizon != world.num_steps() || !IsHeadingDim(samples.human_dims, kHumanHeadingDim))
    ThrowInvalid(
        "PredictHumanGoal: samples of horizon {} with human dims {}: expected horizon {} and "
        "human dims [{} (angle)]",
        samples.horizon, DescribeDims(samples.human_dims), world.num_steps(), kHumanHeadingDim);
  const int human_dim = samples.num_robot_dims();
  std::array<int, socialnav::kNumHumanGoals> counts{};
  std::vector<double> headings(static_cast<std::size_t>(samples.horizon));
  for (int s = 0; s < samples.num_samples; ++s) {
    for (int t = 0; t < samples.horizon; ++t) headings[t] = samples.at(s, t, human_dim);
    ++counts[static_cast<int>(world.ClassifyHumanGoal(headings))];
  }
  HumanGoalPrediction prediction;
  for (int g = 0; g < socialnav::kNumHumanGoals; ++g)
    prediction.fractions[g] = static_cast<double>(counts[g]) / samples.num_samples;
  prediction.goal = MostFrequentGoal(prediction.fractions);
  return prediction;
}

std::string SamplesDigest(const JointActionSamples& samples) {
  internal::Fnv1a64 h;
  h.AddWord(static_cast<std::uint64_t>(samples.num_samples));
  h.AddWord(static_cast<std::uint64_t>(samples.horizon));
  h.AddWord(static_cast<std::uint64_t>(samples.dims()));
  for (const double v : samples.values) h.AddWord(std::bit_cast<std::uint64_t>(v));
  return fmt::format("fnv1a64:{:016x}", h.value());
}

PlannerDecision Decide(const JointSampler& sampler, const SocialNavWorld& world,
                       const socialnav::SocialNavContext& context, int num_samples,
                       std::uint64_t sample_seed) {
  if (std::string why = CheckPlannerFitsWorld(sampler, world); !why.empty())
    ThrowInvalid("planner {} does not fit the social-navigation world: {}", sampler.name(), why);
  PlannerDecision d;
  d.samples = DrawPlannerSamples(sampler, context, num_samples, sample_seed);
  d.executed_sample = MostLikelyRobotPlan(d.samples);
  d.robot_headings_rad.resize(static_cast<std::size_t>(d.samples.horizon));
  for (int t = 0; t < d.samples.horizon; ++t)
    d.robot_headings_rad[t] = d.samples.at(d.executed_sample, t, 0);
  d.prediction = PredictHumanGoal(d.samples, world);
  d.digest = SamplesDigest(d.samples);
  return d;
}

}  // namespace hindsight::socialnav::study
