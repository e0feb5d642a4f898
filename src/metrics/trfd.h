// TRFD baseline (Farid et al. 2022; docs/method.md §1, §4.3): is the realised reward of
// the executed plan in the bottom p-quantile of the planner's predicted
// distribution of that reward?
#pragma once

#include <optional>
#include <span>
#include <vector>

namespace hindsight {

/// Default p of TRFD (ScoreParams::trfd_p).
inline constexpr double kDefaultTrfdP = 0.2;

/// TRFD at one replan.
struct TrfdResult {
  double q = 0.0;        ///< fraction of predicted rewards strictly greater than r_exec, in [0, 1]
  bool flagged = false;  ///< q > 1 - p
  int predicted = 0;     ///< number of predicted rewards (>= 1)
};

/// TRFD of one replan (docs/method.md §4.3):
///     q = |{i : predicted_rewards[i] > r_exec}| / |predicted_rewards|
///     flagged  <=>  q > 1 - p
/// q = 0: the outcome was as good as anything predicted; q = 1: worse than
/// every prediction. Equal rewards do not count (strictly greater).
/// `predicted_rewards`: the executed candidate's reward under each predicted
/// mode or sample, equally weighted, reward units. `r_exec`: its realised
/// reward against the observed futures (the same r as RM / GRM).
/// Returns nullopt when `predicted_rewards` is empty (the replan has no TRFD).
/// Throws InvalidInput unless 0 < p < 1 and every reward (and r_exec) is finite.
std::optional<TrfdResult> ComputeTrfd(std::span<const double> predicted_rewards, double r_exec,
                                      double p = kDefaultTrfdP);

/// Turns per-mode values with probabilities into `samples` equally weighted
/// samples (the form `predicted_rewards` takes, docs/method.md §4.1): mode m gets
/// round(samples · w_m / Σw) copies of values[m] by largest remainder (ties to
/// the lower mode), so the counts sum to `samples` exactly. Weights that sum
/// to 0 put every sample on mode 0.
/// Throws InvalidInput when values and weights differ in size or are empty, a
/// weight is negative or not finite, or samples < 1.
std::vector<double> EquallyWeightedSamples(std::span<const double> values,
                                           std::span<const double> weights, int samples);

/// TRFD of a scene (docs/method.md §4.3): flagged when any replan is; its ranking
/// score is the max q over replans.
struct TrfdScene {
  double max_q = 0.0;       ///< ranking score (column trfd_maxq)
  bool flagged = false;     ///< any replan flagged (column trfd_flag: 1 / 0)
  int flagged_replans = 0;  ///< how many replans were flagged
  int replans = 0;          ///< replans with a TRFD value
};

/// Scene TRFD over the replans that have a value (pass only those); nullopt
/// when there are none (both columns NaN).
std::optional<TrfdScene> AggregateTrfd(std::span<const TrfdResult> per_replan);

}  // namespace hindsight
