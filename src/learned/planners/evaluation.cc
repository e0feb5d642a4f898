#include "learned/planners/evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "core/types.h"
#include "socialnav/world/kinematics.h"

namespace hindsight::learned::planners {
namespace {

using socialnav::kNumOutcomes;
using socialnav::SocialNavWorld;

void CheckShape(const JointSampler& sampler, int horizon, int human_dims, const char* what) {
  if (sampler.horizon() != horizon || sampler.robot_dims().size() != 1 ||
      static_cast<int>(sampler.human_dims().size()) != human_dims)
    ThrowInvalid(
        "{}: sampler '{}' has horizon {} with {} robot and {} human dims: expected horizon {} "
        "with 1 robot and {} human dims",
        what, sampler.name(), sampler.horizon(), sampler.robot_dims().size(),
        sampler.human_dims().size(), horizon, human_dims);
}

void CheckCount(const char* what, const char* field, int value) {
  if (value < 1) ThrowInvalid("{}: {} = {}: must be >= 1", what, field, value);
}

// The robot and human headings of sample s of a [S, T, 2] batch.
void SplitSample(const JointActionSamples& x, int s, std::vector<double>* robot,
                 std::vector<double>* human) {
  robot->resize(x.horizon);
  human->resize(x.horizon);
  for (int t = 0; t < x.horizon; ++t) {
    (*robot)[t] = x.at(s, t, 0);
    (*human)[t] = x.at(s, t, 1);
  }
}

// Adds the classified samples of `x` to per-outcome counts.
void CountOutcomes(const JointActionSamples& x, const SocialNavWorld& world,
                   socialnav::OutcomeProbabilities* counts) {
  std::vector<double> robot, human;
  for (int s = 0; s < x.num_samples; ++s) {
    SplitSample(x, s, &robot, &human);
    (*counts)[world.ClassifyOutcome(robot, human)] += 1.0;
  }
}

void Normalise(socialnav::OutcomeProbabilities* p, int n) {
  for (double& v : *p) v /= n;
}

// Heading-offset trajectories grouped by outcome: the pooled within-group
// standard deviation per step of one agent.
class PooledSpread {
 public:
  explicit PooledSpread(int horizon) : horizon_(horizon) {}
  void Add(int outcome, const std::vector<double>& offsets) {
    groups_[outcome].push_back(offsets);
    ++count_;
  }
  int count() const { return count_; }
  std::vector<double> StdDevPerStep() const {
    std::vector<double> out(horizon_, 0.0);
    for (int t = 0; t < horizon_; ++t) {
      double sum2 = 0.0;
      int n = 0, groups = 0;
      for (const auto& g : groups_) {
        if (g.size() < 2) continue;
        std::vector<double> at(g.size());
        for (std::size_t i = 0; i < g.size(); ++i) at[i] = g[i][t];
        const double mean = socialnav::CircularMean(at);
        for (double v : at) sum2 += std::pow(WrapAngle(v - mean), 2);
        n += static_cast<int>(g.size());
        ++groups;
      }
      out[t] = n > groups ? std::sqrt(sum2 / (n - groups)) : 0.0;
    }
    return out;
  }

 private:
  int horizon_;
  int count_ = 0;
  std::array<std::vector<std::vector<double>>, kNumOutcomes> groups_;
};

// Adds one joint trajectory (absolute headings) to the robot and human spreads.
void AddToSpread(const SocialNavWorld& world, const std::vector<double>& robot,
                 const std::vector<double>& human, PooledSpread* robot_spread,
                 PooledSpread* human_spread) {
  const int outcome = world.ClassifyOutcome(robot, human);
  std::vector<double> r(robot.size()), h(human.size());
  for (std::size_t t = 0; t < robot.size(); ++t) {
    r[t] = WrapAngle(robot[t] - world.options().robot_start.heading_rad);
    h[t] = WrapAngle(human[t] - world.options().human_start.heading_rad);
  }
  robot_spread->Add(outcome, r);
  human_spread->Add(outcome, h);
}

}  // namespace

double OutcomeFrequencyComparison::MaxAbsDifference() const {
  double worst = 0.0;
  for (int o = 0; o < kNumOutcomes; ++o) worst = std::max(worst, std::abs(model[o] - expected[o]));
  return worst;
}

OutcomeFrequencyComparison CompareOutcomeFrequencies(const JointSampler& sampler,
                                                     const socialnav::RuleBasedGenerator& generator,
                                                     int num_contexts, int samples_per_context,
                                                     std::uint64_t seed) {
  constexpr const char* kWhat = "CompareOutcomeFrequencies";
  CheckCount(kWhat, "num_contexts", num_contexts);
  CheckCount(kWhat, "samples_per_context", samples_per_context);
  const SocialNavWorld& world = generator.world();
  CheckShape(sampler, world.num_steps(), 1, kWhat);
  OutcomeFrequencyComparison r;
  for (int c = 0; c < num_contexts; ++c) {
    Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(c)));
    socialnav::SocialNavContext context;
    context.robot_goal = rng.Bernoulli(generator.options().goal0_probability) ? 0 : 1;
    context.behaviour_cue = rng.Uniform();
    CountOutcomes(sampler.Sample(socialnav::SocialNavRuleSampler::ToSamplerContext(context),
                                 samples_per_context, rng),
                  world, &r.model);
  }
  r.num_samples = num_contexts * samples_per_context;
  Normalise(&r.model, r.num_samples);
  r.expected = generator.ExpectedOutcomeFrequencies();
  return r;
}

OutcomeFrequencyComparison CompareOutcomeFrequenciesAt(
    const JointSampler& sampler, const socialnav::RuleBasedGenerator& generator,
    const socialnav::SocialNavContext& context, int num_samples, std::uint64_t seed) {
  constexpr const char* kWhat = "CompareOutcomeFrequenciesAt";
  CheckCount(kWhat, "num_samples", num_samples);
  CheckShape(sampler, generator.world().num_steps(), 1, kWhat);
  OutcomeFrequencyComparison r;
  Rng rng(seed);
  CountOutcomes(
      sampler.Sample(socialnav::SocialNavRuleSampler::ToSamplerContext(context), num_samples, rng),
      generator.world(), &r.model);
  r.num_samples = num_samples;
  Normalise(&r.model, num_samples);
  r.expected = generator.OutcomeProbabilitiesGiven(context);
  return r;
}

double SpreadComparison::MaxLogRatio() const {
  double worst = 0.0;
  auto scan = [&](const std::vector<double>& data, const std::vector<double>& model) {
    for (std::size_t t = 0; t < data.size() && t < model.size(); ++t)
      if (data[t] > 1e-9 && model[t] > 0.0)
        worst = std::max(worst, std::abs(std::log(model[t] / data[t])));
  };
  scan(data_robot_rad, model_robot_rad);
  scan(data_human_rad, model_human_rad);
  return worst;
}

SpreadComparison CompareWithinOutcomeSpread(const JointSampler& sampler,
                                            const SocialNavWorld& world,
                                            std::span<const socialnav::SocialNavDemo> demos,
                                            int samples_per_demo, std::uint64_t seed) {
  constexpr const char* kWhat = "CompareWithinOutcomeSpread";
  if (demos.empty()) ThrowInvalid("{}: no demos: needs at least one", kWhat);
  CheckCount(kWhat, "samples_per_demo", samples_per_demo);
  const int T = world.num_steps();
  CheckShape(sampler, T, 1, kWhat);
  PooledSpread data_robot(T), data_human(T), model_robot(T), model_human(T);
  std::vector<double> robot, human;
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const socialnav::SocialNavDemo& d = demos[i];
    AddToSpread(world, d.robot_headings_rad, d.human_headings_rad, &data_robot, &data_human);
    Rng rng(DeriveSeed(seed, i));
    const JointActionSamples x = sampler.Sample(
        socialnav::SocialNavRuleSampler::ToSamplerContext({d.behaviour_cue, d.primary_goal}),
        samples_per_demo, rng);
    for (int s = 0; s < x.num_samples; ++s) {
      SplitSample(x, s, &robot, &human);
      AddToSpread(world, robot, human, &model_robot, &model_human);
    }
  }
  SpreadComparison r;
  r.data_robot_rad = data_robot.StdDevPerStep();
  r.data_human_rad = data_human.StdDevPerStep();
  r.model_robot_rad = model_robot.StdDevPerStep();
  r.model_human_rad = model_human.StdDevPerStep();
  r.data_count = data_robot.count();
  r.model_count = model_robot.count();
  return r;
}

double StepSpread::MaxLogRatio() const {
  double worst = 0.0;
  for (std::size_t i = 0; i < reference.size() && i < model.size(); ++i)
    if (reference[i] > 1e-9 && model[i] > 0.0)
      worst = std::max(worst, std::abs(std::log(model[i] / reference[i])));
  return worst;
}

StepSpread ComparePerStepSpread(const JointSampler& sampler, const JointSampler& reference,
                                const SamplerContext& context, int num_samples,
                                std::uint64_t seed) {
  constexpr const char* kWhat = "ComparePerStepSpread";
  if (num_samples < 2) ThrowInvalid("{}: num_samples = {}: must be >= 2", kWhat, num_samples);
  const int human = static_cast<int>(reference.human_dims().size());
  if (reference.robot_dims().size() != 1)
    ThrowInvalid("{}: the reference must have one robot dim", kWhat);
  CheckShape(sampler, reference.horizon(), human, kWhat);
  auto spread = [&](const JointSampler& s, std::uint64_t stream_seed) {
    Rng rng(stream_seed);
    const JointActionSamples x = s.Sample(context, num_samples, rng);
    std::vector<double> out(static_cast<std::size_t>(x.horizon) * x.dims());
    std::vector<double> column(x.num_samples);
    for (int t = 0; t < x.horizon; ++t)
      for (int d = 0; d < x.dims(); ++d) {
        for (int i = 0; i < x.num_samples; ++i) column[i] = x.at(i, t, d);
        const bool angle = x.dim(d).is_angle;
        double centre = 0.0;
        if (angle) {
          centre = socialnav::CircularMean(column);
        } else {
          for (double v : column) centre += v;
          centre /= x.num_samples;
        }
        double sum2 = 0.0;
        for (double v : column) sum2 += std::pow(angle ? WrapAngle(v - centre) : v - centre, 2);
        out[static_cast<std::size_t>(t) * x.dims() + d] = std::sqrt(sum2 / (x.num_samples - 1));
      }
    return out;
  };
  StepSpread r;
  r.horizon = reference.horizon();
  r.dims = 1 + human;
  r.model = spread(sampler, seed);
  r.reference = spread(reference, DeriveSeed(seed, 1));
  return r;
}

CodeOutcomeTable TabulateCodes(std::span<const int> codes, std::span<const int> outcomes,
                               int num_codes) {
  if (codes.empty() || codes.size() != outcomes.size())
    ThrowInvalid("TabulateCodes: {} codes and {} outcomes: expected the same number >= 1",
                 codes.size(), outcomes.size());
  if (num_codes < 1) ThrowInvalid("TabulateCodes: num_codes = {}: must be >= 1", num_codes);
  CodeOutcomeTable t;
  t.counts.assign(num_codes, {});
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (codes[i] < 0 || codes[i] >= num_codes)
      ThrowInvalid("TabulateCodes: codes[{}] = {}: must be in [0, {})", i, codes[i], num_codes);
    if (outcomes[i] < 0 || outcomes[i] >= kNumOutcomes)
      ThrowInvalid("TabulateCodes: outcomes[{}] = {}: must be in [0, {})", i, outcomes[i],
                   kNumOutcomes);
    ++t.counts[codes[i]][outcomes[i]];
  }
  const double n = static_cast<double>(codes.size());
  int pure = 0;
  for (const auto& row : t.counts) {
    int total = 0;
    for (int c : row) total += c;
    const auto best = std::max_element(row.begin(), row.end());  // first maximum: lower id
    t.usage.push_back(total / n);
    t.majority.push_back(total > 0 ? static_cast<int>(best - row.begin()) : -1);
    pure += *best;
  }
  t.purity = pure / n;
  return t;
}

GoalReachRates MeasureGoalReaching(const JointSampler& sampler,
                                   const perception::PerceptionWorld& world, int samples_per_bit,
                                   std::uint64_t seed) {
  constexpr const char* kWhat = "MeasureGoalReaching";
  CheckCount(kWhat, "samples_per_bit", samples_per_bit);
  CheckShape(sampler, world.num_steps(), 0, kWhat);
  GoalReachRates r;
  r.samples_per_bit = samples_per_bit;
  std::vector<double> headings(world.num_steps());
  for (int bit = 0; bit < 2; ++bit) {
    Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(bit)));
    const JointActionSamples x = sampler.Sample(
        perception::PerceptionRuleSampler::ToSamplerContext(bit == 1), samples_per_bit, rng);
    int correct = 0, none = 0;
    for (int s = 0; s < x.num_samples; ++s) {
      for (int t = 0; t < x.horizon; ++t) headings[t] = x.at(s, t, 0);
      const int goal = world.ReachedGoal(headings);
      correct += goal == perception::PerceptionWorld::GoalFor(bit == 1);
      none += goal < 0;
    }
    r.correct_goal[bit] = static_cast<double>(correct) / samples_per_bit;
    r.no_goal[bit] = static_cast<double>(none) / samples_per_bit;
  }
  return r;
}

double MeasureSamplesPerSecond(const JointSampler& sampler, const SamplerContext& context,
                               int num_samples, double min_seconds) {
  using Clock = std::chrono::steady_clock;
  Rng rng(1);
  const auto start = Clock::now();
  long long samples = 0;
  double elapsed = 0.0;
  do {
    samples += sampler.Sample(context, num_samples, rng).num_samples;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < min_seconds);
  return static_cast<double>(samples) / elapsed;
}

}  // namespace hindsight::learned::planners
