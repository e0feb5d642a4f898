// Failure mining (docs/method.md §1, §4.3): the scenes with the highest score.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hindsight {

/// How many scenes `--top` asks for: a fraction F in (0, 1) of the scenes, or
/// a count N >= 1.
struct TopSpec {
  enum class Kind { kFraction, kCount };
  Kind kind = Kind::kFraction;
  double fraction = 0.2;  ///< F, 0 < F < 1 (used when kind == kFraction)
  std::size_t count = 0;  ///< N >= 1 (used when kind == kCount)

  /// Parses a `--top` value:
  ///   - an integer written with digits only ("20", "1") is a count N >= 1;
  ///   - a decimal number strictly between 0 and 1 ("0.2", ".25", "2e-1") is a
  ///     fraction F.
  /// Anything else throws InvalidInput with the value and the rule: "0",
  /// "-3", "1.0", "2.5", "1.5", "abc", "", " 3", "nan". "1" is the count 1;
  /// "1.0" is rejected (write an integer count or a fraction in (0, 1)).
  static TopSpec Parse(std::string_view text);
  /// A fraction; throws InvalidInput unless 0 < f < 1.
  static TopSpec Fraction(double f);
  /// A count; throws InvalidInput unless n >= 1.
  static TopSpec Count(std::size_t n);

  /// How many scenes to mine out of `num_scored` scenes that have a score:
  /// ceil(F * num_scored) for a fraction, min(N, num_scored) for a count.
  /// F * num_scored within 1e-9 (relative) of an integer counts as that
  /// integer, so 0.55 of 100 is 55 although 0.55 * 100 = 55.000000000000007 in
  /// floating point. A fraction of >= 1 scene always takes at least 1.
  std::size_t Resolve(std::size_t num_scored) const;
};

/// The top scenes by score (docs/method.md §4.3): order by score descending, ties by
/// scene id ascending (then by index), and take `top.Resolve(N)` of them,
/// where N is the number of scenes with a non-NaN score. NaN scores (a metric
/// with nothing to measure in that scene) are never mined and do not count in
/// N. Returns indices into `scores` in rank order (highest first).
/// `scores[i]` and `scene_ids[i]` describe scene i.
/// Throws InvalidInput when the two spans differ in size.
std::vector<std::size_t> MineTop(std::span<const double> scores,
                                 std::span<const std::string> scene_ids, const TopSpec& top);

/// The failure set of a label-type metric (TRFD's 0/1 flag): the indices i
/// with values[i] >= 0.5, ascending. NaN is never in the set.
std::vector<std::size_t> MineFlagged(std::span<const double> values);

}  // namespace hindsight
