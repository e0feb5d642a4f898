#include "socialnav/world/rule_based.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "core/error.h"

namespace hindsight::socialnav {

namespace {

double Phi(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// P(δ + ε < c) for ε ~ N(0, σ²) (σ = 0: δ < c, as Sample decides).
double ProbabilityBelow(double c, double delta, double sigma) {
  if (sigma == 0.0) return delta < c ? 1.0 : 0.0;
  return Phi((c - delta) / sigma);
}

// P(δ + ε > c) (σ = 0: δ > c).
double ProbabilityAbove(double c, double delta, double sigma) {
  if (sigma == 0.0) return delta > c ? 1.0 : 0.0;
  return 1.0 - Phi((c - delta) / sigma);
}

// G(x) = ∫_{-inf}^x Φ(u/σ) du = x Φ(x/σ) + σ φ(x/σ); max(x, 0) for σ = 0.
double IntegratedPhi(double x, double sigma) {
  if (sigma == 0.0) return std::max(x, 0.0);
  const double z = x / sigma;
  const double density = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
  return x * Phi(z) + sigma * density;
}

// ∫0^1 P(δ + ε < c) dδ for δ ~ U[0, 1].
double ExpectedBelow(double c, double sigma) {
  return IntegratedPhi(c, sigma) - IntegratedPhi(c - 1.0, sigma);
}

std::string CheckProbability(const char* field, double p) {
  if (!(p >= 0.0 && p <= 1.0)) return fmt::format("{} = {}: must be in [0, 1]", field, p);
  return {};
}

}  // namespace

std::string RuleBasedOptions::Validate() const {
  if (!std::isfinite(cue_noise_stddev) || !(cue_noise_stddev >= 0.0))
    return fmt::format("cue_noise_stddev = {}: must be finite and >= 0", cue_noise_stddev);
  if (!(left_threshold >= 0.0 && left_threshold < right_threshold))
    return fmt::format("left_threshold = {}: must be in [0, right_threshold = {})", left_threshold,
                       right_threshold);
  if (!(right_threshold <= 1.0))
    return fmt::format("right_threshold = {}: must be in (left_threshold = {}, 1]", right_threshold,
                       left_threshold);
  if (std::string why = CheckProbability("switch_probability", switch_probability); !why.empty())
    return why;
  return CheckProbability("goal0_probability", goal0_probability);
}

RuleBasedGenerator::RuleBasedGenerator(SocialNavWorld world, const RuleBasedOptions& options)
    : world_(std::move(world)), options_(options) {
  if (const std::string why = options_.Validate(); !why.empty())
    ThrowInvalid("RuleBasedOptions.{}", why);
}

void RuleBasedGenerator::CheckContext(const char* what, const SocialNavContext& context) const {
  if (!(context.behaviour_cue >= 0.0 && context.behaviour_cue <= 1.0))
    ThrowInvalid("{}: behaviour_cue = {}: must be in [0, 1]", what, context.behaviour_cue);
  if (context.robot_goal < 0 || context.robot_goal >= kNumRobotGoals)
    ThrowInvalid("{}: robot_goal = {}: must be 0 or 1", what, context.robot_goal);
}

SocialNavDemo RuleBasedGenerator::Sample(const SocialNavContext& context, Rng& rng) const {
  CheckContext("RuleBasedGenerator::Sample", context);
  const SocialNavWorldOptions& w = world_.options();
  SocialNavDemo demo;
  demo.behaviour_cue = context.behaviour_cue;
  demo.primary_goal = context.robot_goal;
  demo.cue_noise = options_.cue_noise_stddev * rng.Normal();
  const double noisy_cue = context.behaviour_cue + demo.cue_noise;
  demo.human_goal = noisy_cue < options_.left_threshold    ? HumanGoal::kLeft
                    : noisy_cue > options_.right_threshold ? HumanGoal::kRight
                                                           : HumanGoal::kStraight;
  demo.conflict = world_.Conflicts(demo.human_goal, context.robot_goal);
  demo.robot_goal = demo.conflict && rng.Bernoulli(options_.switch_probability)
                        ? 1 - context.robot_goal
                        : context.robot_goal;
  demo.human_headings_rad =
      RolloutHeadings(w.human, w.human_start, w.human_goals[static_cast<int>(demo.human_goal)],
                      w.human_controller, w.num_steps, w.dt_s, &rng);
  demo.robot_headings_rad = RolloutHeadings(w.robot, w.robot_start, w.robot_goals[demo.robot_goal],
                                            w.robot_controller, w.num_steps, w.dt_s, &rng);
  return demo;
}

std::vector<SocialNavDemo> RuleBasedGenerator::Generate(int count, std::uint64_t seed) const {
  if (count < 0) ThrowInvalid("RuleBasedGenerator::Generate: count = {}: must be >= 0", count);
  std::vector<SocialNavDemo> demos;
  demos.reserve(count);
  for (int i = 0; i < count; ++i) {
    Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(i)));
    SocialNavContext context;
    context.robot_goal = rng.Bernoulli(options_.goal0_probability) ? 0 : 1;
    context.behaviour_cue = rng.Uniform();
    demos.push_back(Sample(context, rng));
  }
  return demos;
}

HumanGoalProbabilities RuleBasedGenerator::HumanGoalProbabilitiesGiven(double behaviour_cue) const {
  CheckContext("RuleBasedGenerator::HumanGoalProbabilitiesGiven", {behaviour_cue, 0});
  const double sigma = options_.cue_noise_stddev;
  const double left = ProbabilityBelow(options_.left_threshold, behaviour_cue, sigma);
  const double right = ProbabilityAbove(options_.right_threshold, behaviour_cue, sigma);
  return {left, std::max(0.0, 1.0 - left - right), right};
}

std::array<double, kNumRobotGoals> RuleBasedGenerator::RobotGoalProbabilities(
    HumanGoal h, int primary_goal) const {
  std::array<double, kNumRobotGoals> p{};
  const double keep = world_.Conflicts(h, primary_goal) ? 1.0 - options_.switch_probability : 1.0;
  p[primary_goal] = keep;
  p[1 - primary_goal] = 1.0 - keep;
  return p;
}

OutcomeProbabilities RuleBasedGenerator::OutcomeProbabilitiesGiven(
    const SocialNavContext& context) const {
  CheckContext("RuleBasedGenerator::OutcomeProbabilitiesGiven", context);
  const HumanGoalProbabilities ph = HumanGoalProbabilitiesGiven(context.behaviour_cue);
  OutcomeProbabilities p{};
  for (int h = 0; h < kNumHumanGoals; ++h) {
    const auto pr = RobotGoalProbabilities(static_cast<HumanGoal>(h), context.robot_goal);
    for (int r = 0; r < kNumRobotGoals; ++r)
      p[OutcomeId(static_cast<HumanGoal>(h), r)] = ph[h] * pr[r];
  }
  return p;
}

HumanGoalProbabilities RuleBasedGenerator::ExpectedHumanGoalFrequencies() const {
  const double sigma = options_.cue_noise_stddev;
  const double left = ExpectedBelow(options_.left_threshold, sigma);
  const double right = 1.0 - ExpectedBelow(options_.right_threshold, sigma);
  return {left, std::max(0.0, 1.0 - left - right), right};
}

OutcomeProbabilities RuleBasedGenerator::ExpectedOutcomeFrequencies() const {
  const HumanGoalProbabilities ph = ExpectedHumanGoalFrequencies();
  const double pg[kNumRobotGoals] = {options_.goal0_probability, 1.0 - options_.goal0_probability};
  OutcomeProbabilities p{};
  for (int h = 0; h < kNumHumanGoals; ++h)
    for (int g = 0; g < kNumRobotGoals; ++g) {
      const auto pr = RobotGoalProbabilities(static_cast<HumanGoal>(h), g);
      for (int r = 0; r < kNumRobotGoals; ++r)
        p[OutcomeId(static_cast<HumanGoal>(h), r)] += ph[h] * pg[g] * pr[r];
    }
  return p;
}

// ---------------------------------------------------------------------------
// The JointSampler.

namespace {
std::vector<ActionDim> RobotDims() { return {{"robot_heading_rad", true}}; }
std::vector<ActionDim> HumanDims() { return {{"human_heading_rad", true}}; }
}  // namespace

SocialNavRuleSampler::SocialNavRuleSampler(RuleBasedGenerator generator)
    : generator_(std::move(generator)) {}

std::vector<ActionDim> SocialNavRuleSampler::robot_dims() const { return RobotDims(); }
std::vector<ActionDim> SocialNavRuleSampler::human_dims() const { return HumanDims(); }

SocialNavContext SocialNavRuleSampler::ContextFrom(const SamplerContext& context) {
  const double cue = context.Get("behaviour_cue");
  const double goal = context.Get("robot_goal");
  if (!(cue >= 0.0 && cue <= 1.0))
    ThrowInvalid("socialnav_rules: context behaviour_cue = {}: must be in [0, 1]", cue);
  if (goal != 0.0 && goal != 1.0)
    ThrowInvalid("socialnav_rules: context robot_goal = {}: must be exactly 0 or 1", goal);
  return {cue, static_cast<int>(goal)};
}

SamplerContext SocialNavRuleSampler::ToSamplerContext(const SocialNavContext& context) {
  SamplerContext c;
  c.Set("behaviour_cue", context.behaviour_cue);
  c.Set("robot_goal", static_cast<double>(context.robot_goal));
  return c;
}

JointActionSamples SocialNavRuleSampler::DoSample(const SamplerContext& context, int num_samples,
                                                  Rng& rng) const {
  const SocialNavContext c = ContextFrom(context);
  std::vector<SocialNavDemo> demos;
  demos.reserve(num_samples);
  for (int s = 0; s < num_samples; ++s) demos.push_back(generator_.Sample(c, rng));
  return ToJointSamples(demos, generator_.world());
}

JointActionSamples ToJointSamples(const std::vector<SocialNavDemo>& demos,
                                  const SocialNavWorld& world) {
  if (demos.empty()) ThrowInvalid("ToJointSamples: no demos: needs at least one");
  const std::size_t T = static_cast<std::size_t>(world.num_steps());
  JointActionSamples out;
  out.num_samples = static_cast<int>(demos.size());
  out.horizon = world.num_steps();
  out.robot_dims = RobotDims();
  out.human_dims = HumanDims();
  out.values.reserve(demos.size() * T * 2);
  for (std::size_t s = 0; s < demos.size(); ++s) {
    const SocialNavDemo& d = demos[s];
    if (d.robot_headings_rad.size() != T || d.human_headings_rad.size() != T)
      ThrowInvalid(
          "ToJointSamples: demos[{}] has {} robot and {} human heading actions: expected "
          "num_steps = {} each",
          s, d.robot_headings_rad.size(), d.human_headings_rad.size(), T);
    for (std::size_t t = 0; t < T; ++t) {
      out.values.push_back(d.robot_headings_rad[t]);
      out.values.push_back(d.human_headings_rad[t]);
    }
  }
  return out;
}

}  // namespace hindsight::socialnav
