// Component-level baselines ADE / FDE (docs/method.md §1, §4.3): the displacement of a
// human's predicted modes from the human's observed future, over the rows of
// the horizon where the human was observed.
//
// Aggregation rule (docs/method.md §4.3), in three levels:
//   1. per human per replan: ComputeDisplacement below (nullopt when the
//      human has no observed row in the horizon; such a human is skipped);
//   2. per replan: MeanOverHumans, the mean over the humans that have a value
//      (nullopt when none has: the replan has no ADE/FDE);
//   3. per scene: the mean over the replans that have a value. Encode a
//      replan without a value as NaN and call AggregateSteps (aggregate.h):
//      its `avg` is that mean and its `wst` the worst replan.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "core/types.h"

namespace hindsight {

/// Displacement errors of one human (or their mean over humans), metres.
struct DisplacementErrors {
  double ade_m = 0.0;      ///< ADE of the most likely mode
  double fde_m = 0.0;      ///< FDE of the most likely mode
  double min_ade_m = 0.0;  ///< minADE_k: min ADE over the k most probable modes
  double min_fde_m = 0.0;  ///< minFDE_k: min FDE over the k most probable modes
};

/// ComputeDisplacement's answer for one human at one replan.
struct HumanDisplacement {
  DisplacementErrors errors;
  int most_likely_mode = 0;   ///< argmax_m probs[m], ties to the lower index
  int observed_rows = 0;      ///< number of rows with mask != 0 (>= 1)
  int last_observed_row = 0;  ///< the row FDE is measured at
};

/// ADE / FDE of one human's predicted modes against the observed future
/// (docs/method.md §4.3), over the observed rows O = {h : observed_mask[h] != 0}:
///     ADE_m = (1/|O|) sum_{h in O} || modes[m, h] - observed[h] ||
///     FDE_m = || modes[m, h_last] - observed[h_last] ||,  h_last = max O
/// Most likely = argmax_m probs[m] (ties to the lower index). minADE_k and
/// minFDE_k are the minima over the k most probable modes (probability
/// descending, ties to the lower index first), each minimised independently
/// (nuScenes style: the two minima may come from different modes); all modes
/// when there are fewer than k.
///
/// `modes`: [M, H] positions row-major (mode m, row h at m * H + h), world
/// frame, metres. `probs`: [M] mode probabilities (only their order matters;
/// they need not sum to 1). `observed`: [H] observed positions, metres; rows
/// with mask 0 are never read for their value (may hold NaN). `observed_mask`:
/// [H], non-zero where the human was observed. `k` >= 1.
/// Returns nullopt when no row is observed (the human has no ADE/FDE here).
/// Throws InvalidInput when M = 0, observed_mask.size() != observed.size(),
/// modes.size() != M * H, a probability is negative or not finite, or k < 1.
std::optional<HumanDisplacement> ComputeDisplacement(std::span<const Point2> modes,
                                                     std::span<const double> probs,
                                                     std::span<const Point2> observed,
                                                     std::span<const std::uint8_t> observed_mask,
                                                     int k);

/// The per-replan value (docs/method.md §4.3): the field-wise mean of the humans'
/// errors, over the humans that have a value (pass only those). nullopt when
/// `per_human` is empty (the replan has no ADE/FDE and is skipped by the scene
/// mean).
std::optional<DisplacementErrors> MeanOverHumans(std::span<const DisplacementErrors> per_human);

}  // namespace hindsight
