// Canonical regret (RM) and generalized regret (GRM) of one replanning step
// (docs/method.md §1, §4.3; "Not All Errors Are Made Equal", CoRL 2024).
//
// Everything here is evaluated on rewards computed against the *observed*
// future of the humans, never against the predictions.
#pragma once

#include <span>

namespace hindsight {

/// What ComputeRegret found for one replanning step.
struct RegretResult {
  double rm = 0.0;      ///< canonical regret, reward units: max_k r_k - r_exec (>= 0)
  double grm = 0.0;     ///< generalized regret, in [0, 1]: max_k P(a_k) - P(a_exec)
  int executed = 0;     ///< index of the executed candidate (as given)
  int best = 0;         ///< argmax_k r_k, ties to the lowest index
  double r_exec = 0.0;  ///< reward of the executed candidate
  double r_best = 0.0;  ///< reward of the best candidate
  double p_exec = 0.0;  ///< Luce-Shepard probability of the executed candidate
  double p_best = 0.0;  ///< Luce-Shepard probability of the best candidate (= max_k P(a_k))
};

/// Luce-Shepard choice probabilities of a candidate set (docs/method.md §1):
///     P(a_k) = exp(beta r_k) / sum_j exp(beta r_j)
/// computed by log-sum-exp (shifted by max_j r_j), so rewards like +-1e4 with
/// beta = 1 neither overflow nor lose the leading candidates. beta = 0 gives the
/// uniform distribution 1/K.
///
/// `rewards`: r_k of the K candidates, reward units. `beta`: rationality,
/// 1 / reward units. `out`: receives P(a_k), same size as `rewards`; sums to 1.
/// Throws InvalidInput when `rewards` is empty, `out.size() != rewards.size()`,
/// a reward is not finite, or beta is not finite or is negative.
void ChoiceProbabilities(std::span<const double> rewards, double beta, std::span<double> out);

/// Regret of one replanning step (docs/method.md §1):
///     RM_t  = max_k r_k - r_exec
///     GRM_t = max_k P(a_k | .) - P(a_exec | .),  P the Luce-Shepard rule above.
/// `rewards`: r_k = R(a_k, observed human futures, ...) of every candidate,
/// reward units. `executed`: index of the executed candidate in `rewards`.
/// `beta`: Luce-Shepard rationality (1 in the paper); beta = 0 makes every
/// candidate equally likely and GRM 0. A single candidate has RM = GRM = 0.
/// When the executed candidate ties the best, RM and GRM are exactly 0.
/// Throws InvalidInput when `rewards` is empty, `executed` is not in
/// [0, rewards.size()), a reward is not finite, or beta is not finite or is
/// negative (messages name the offending value).
RegretResult ComputeRegret(std::span<const double> rewards, int executed, double beta);

}  // namespace hindsight
