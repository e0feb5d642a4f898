// Scene splits of the fine-tuning case study (`hindsight casestudy`, paper
// §5): the ranking of scenes by regret, the seeded stratified held-out
// evaluation set (paper: 3 failure-set + 17 other scenes out of 96), and the
// fine-tuning sets built from the rest of the scenes (the pool). Scenes are
// named by id; every list keeps the rank order it was given (highest regret
// first), and every random draw comes from an explicit seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hindsight::casestudy {

/// A scene and the score that ranks it (e.g. its AvgReg).
struct RankedScene {
  std::string id;      ///< scene id; unique
  double score = 0.0;  ///< ranking score (higher = worse); NaN = not scored
};

/// Scene ids by score descending, ties by id ascending; NaN scores rank last
/// (among themselves by id ascending). Throws InvalidInput naming a
/// duplicate id.
std::vector<std::string> RankDescending(std::vector<RankedScene> scenes);

/// How many scenes the held-out evaluation set draws from each stratum.
struct HoldoutSizes {
  int high = 3;  ///< drawn from the failure set (flagged scenes); >= 0
  int low = 17;  ///< drawn from the other scenes; >= 0

  /// Empty when valid, else "high = -1: must be >= 0".
  std::string Validate() const;
};

/// The paper's 3 high + 17 low held-out scenes at N = 96, scaled with the
/// number of scenes: high = lround(3 · scenes / 96), low =
/// lround(17 · scenes / 96) (halves round away from zero), each at least 1
/// when scenes >= 2 (so 96 -> 3/17, 480 -> 15/85, 12 -> 1/2).
/// Throws InvalidInput when scenes < 0.
HoldoutSizes ScaledHoldout(int scenes);

/// A held-out evaluation set and the pool the fine-tuning sets come from;
/// every list in rank order. Together they hold every scene exactly once.
struct Split {
  std::vector<std::string> heldout_high;  ///< held-out scenes of the failure set
  std::vector<std::string> heldout_low;   ///< held-out scenes outside it
  std::vector<std::string> pool;          ///< every other scene
};

/// Draws the stratified held-out set. `ranked` is every scene, highest regret
/// first; its first `flagged` scenes are the failure set.
///
/// The draw: sizes.high of the `flagged` failure-set positions by a partial
/// Fisher–Yates shuffle with Rng(DeriveSeed(seed, 0)) (for i = 0..k−1, swap
/// position i with position i + rng.Below(m − i) of the candidate list, keep
/// the first k), and sizes.low of the other positions the same way with
/// Rng(DeriveSeed(seed, 1)); the two strata draw independently.
///
/// Throws InvalidInput when sizes fail Validate, flagged < 0 or
/// flagged > ranked.size(), sizes.high > flagged, sizes.low >
/// ranked.size() − flagged (the message gives the numbers), or an id repeats.
Split StratifiedHoldout(const std::vector<std::string>& ranked, int flagged, HoldoutSizes sizes,
                        std::uint64_t seed);

// Fine-tuning sets. `pool` is in rank order (highest AvgReg first); every set
// is returned in pool order. Each throws InvalidInput when a count is < 0 or
// more than the scenes it is drawn from, or an id of `pool` repeats.

/// The k lowest-ranked scenes of the pool (its last k).
std::vector<std::string> LowestK(const std::vector<std::string>& pool, int k);

/// The k highest-ranked scenes of the pool (its first k).
std::vector<std::string> HighestK(const std::vector<std::string>& pool, int k);

/// k scenes of the pool uniformly without replacement: the partial
/// Fisher–Yates draw of StratifiedHoldout over all pool positions with
/// Rng(seed).
std::vector<std::string> RandomK(const std::vector<std::string>& pool, int k, std::uint64_t seed);

/// The dose mix: the high_count highest scenes of the pool plus
/// total − high_count drawn uniformly from the rest of the pool (the partial
/// Fisher–Yates draw with Rng(seed) over pool positions high_count..end).
/// DoseMix(pool, 0, k, s) == RandomK(pool, k, s) and
/// DoseMix(pool, k, k, s) == HighestK(pool, k). Throws InvalidInput unless
/// 0 <= high_count <= total <= pool.size().
std::vector<std::string> DoseMix(const std::vector<std::string>& pool, int high_count, int total,
                                 std::uint64_t seed);

/// The scenes of the pool that are in `flagged_ids` (the failure set; ids
/// not in the pool, e.g. held out, are ignored).
std::vector<std::string> FlaggedInPool(const std::vector<std::string>& pool,
                                       const std::vector<std::string>& flagged_ids);

}  // namespace hindsight::casestudy
