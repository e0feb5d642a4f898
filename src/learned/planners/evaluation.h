// How well a generative planner reproduces its training data (torch-free:
// any JointSampler, so the rule-based samplers serve as the reference and the
// tests' oracle). The trainers' summaries, the tests' acceptance criteria and
// docs/genplan.md's figures come from these functions.
//
//  - outcome frequencies of a social-navigation sampler (classified with
//    SocialNavWorld::ClassifyOutcome) against the generator's exact ones,
//    marginally (δ ~ U[0, 1), g^R as in the data) or at one context;
//  - the per-step within-outcome spread of the heading offsets, samples
//    against data (the KDE of generalized regret needs a realistic spread);
//  - the code/outcome table of the VQ-VAE (purity);
//  - the goal-reaching rates of a perception sampler per sensor bit;
//  - sampling throughput.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "generative/sampler.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::learned::planners {

/// Outcome frequencies of a sampler next to the generator's exact ones.
struct OutcomeFrequencyComparison {
  socialnav::OutcomeProbabilities model{};     ///< fraction of samples per outcome id
  socialnav::OutcomeProbabilities expected{};  ///< the generator's exact probabilities
  int num_samples = 0;                         ///< samples classified

  /// max over outcomes of |model − expected|.
  double MaxAbsDifference() const;
};

/// The marginal outcome frequencies: `num_contexts` contexts, context c drawn
/// from Rng(DeriveSeed(seed, c)) as the generator's data set draws them (g^R =
/// 0 with goal0_probability, else 1; then δ ~ U[0, 1)), then
/// `samples_per_context` samples from the same Rng, each classified by
/// world().ClassifyOutcome; `expected` = ExpectedOutcomeFrequencies(). The
/// sampler must have one robot and one human dimension of the world's
/// horizon (SocialNavRuleSampler's). Throws InvalidInput for counts < 1 or a
/// sampler of the wrong shape.
OutcomeFrequencyComparison CompareOutcomeFrequencies(const JointSampler& sampler,
                                                     const socialnav::RuleBasedGenerator& generator,
                                                     int num_contexts, int samples_per_context,
                                                     std::uint64_t seed);

/// The outcome frequencies at one context: `num_samples` samples from
/// Rng(seed) against OutcomeProbabilitiesGiven(context). Throws as above.
OutcomeFrequencyComparison CompareOutcomeFrequenciesAt(
    const JointSampler& sampler, const socialnav::RuleBasedGenerator& generator,
    const socialnav::SocialNavContext& context, int num_samples, std::uint64_t seed);

/// The within-outcome spread per step of the heading offsets, samples against
/// data: for each agent and step t, the pooled standard deviation
/// sqrt(Σ_o Σ_i wrap(a_it − m_ot)² / (n − groups)) over the outcome groups o
/// (m_ot the group's circular mean at t; groups of fewer than 2 members are
/// left out), rad. Both data and samples are grouped by ClassifyOutcome.
struct SpreadComparison {
  std::vector<double> data_robot_rad;   ///< [T]
  std::vector<double> model_robot_rad;  ///< [T]
  std::vector<double> data_human_rad;   ///< [T]
  std::vector<double> model_human_rad;  ///< [T]
  int data_count = 0;                   ///< demos used
  int model_count = 0;                  ///< samples used

  /// max over steps and agents of |log(model / data)| (where data > 1e-9),
  /// the worst ratio of spreads on a log scale.
  double MaxLogRatio() const;
};

/// The spreads of `demos` and of `samples_per_demo` samples drawn at each
/// demo's own context (from Rng(DeriveSeed(seed, i)) for demo i), so both
/// cover the same contexts. Throws InvalidInput for no demos,
/// samples_per_demo < 1 or a sampler of the wrong shape.
SpreadComparison CompareWithinOutcomeSpread(const JointSampler& sampler,
                                            const socialnav::SocialNavWorld& world,
                                            std::span<const socialnav::SocialNavDemo> demos,
                                            int samples_per_demo, std::uint64_t seed);

/// The per-step spread of two samplers at one context: for each step t and
/// dimension d, the standard deviation over the samples of
/// wrap(x − circular mean) for angles, x − mean otherwise.
struct StepSpread {
  int horizon = 0;
  int dims = 0;
  std::vector<double> model;      ///< [T, D], the sampler's
  std::vector<double> reference;  ///< [T, D], the reference sampler's (e.g. the data's generator)

  /// max over (t, d) of |log(model / reference)| where reference > 1e-9.
  double MaxLogRatio() const;
};

/// `num_samples` (>= 2) samples of `sampler` (from Rng(seed)) and of
/// `reference` (from Rng(DeriveSeed(seed, 1))) at `context`. Both must have
/// the same horizon and dims (throws InvalidInput otherwise).
StepSpread ComparePerStepSpread(const JointSampler& sampler, const JointSampler& reference,
                                const SamplerContext& context, int num_samples, std::uint64_t seed);

/// The VQ-VAE's codes against the true joint outcomes of the data.
struct CodeOutcomeTable {
  std::vector<std::array<int, socialnav::kNumOutcomes>> counts;  ///< [K][outcome]
  std::vector<double> usage;  ///< [K], fraction of examples assigned to each code
  std::vector<int> majority;  ///< [K], the most frequent outcome of each code (-1: unused)
  /// Σ_k max_o counts[k][o] / N: 1 when every code holds one outcome only.
  double purity = 0.0;
};

/// Tabulates code assignments against outcome ids (same length N >= 1,
/// codes in [0, K), outcomes in [0, kNumOutcomes); throws InvalidInput
/// otherwise). Majority ties go to the lower outcome id.
CodeOutcomeTable TabulateCodes(std::span<const int> codes, std::span<const int> outcomes,
                               int num_codes);

/// Goal reaching of a perception sampler.
struct GoalReachRates {
  /// [bit]: fraction of the samples drawn under sensor bit b that reach
  /// PerceptionWorld::GoalFor(b) (ReachedGoal).
  std::array<double, 2> correct_goal{};
  /// [bit]: fraction that reach neither goal.
  std::array<double, 2> no_goal{};
  int samples_per_bit = 0;
};

/// `samples_per_bit` samples under each bit (bit b from Rng(DeriveSeed(seed,
/// b))). The sampler must have one robot dimension of the world's horizon and
/// read "sensor_bit". Throws InvalidInput for samples_per_bit < 1 or a wrong
/// shape.
GoalReachRates MeasureGoalReaching(const JointSampler& sampler,
                                   const perception::PerceptionWorld& world, int samples_per_bit,
                                   std::uint64_t seed);

/// Samples per second of sampler.Sample(context, num_samples, rng), timed over
/// repeated calls until at least `min_seconds` of wall time (at least one
/// call), on the calling thread.
double MeasureSamplesPerSecond(const JointSampler& sampler, const SamplerContext& context,
                               int num_samples, double min_seconds = 0.5);

}  // namespace hindsight::learned::planners
