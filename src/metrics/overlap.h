// Agreement between metrics (docs/method.md §1, §4.3): overlap of their failure sets
// and rank correlation of their scores.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace hindsight {

/// The failure set of one metric: indices of scenes (into one shared scene
/// list, e.g. what MineTop / MineFlagged return). Duplicates count once.
struct FailureSet {
  std::string name;                 ///< e.g. "grm", "ade", "trfd"
  std::vector<std::size_t> scenes;  ///< scene indices
};

/// Overlap of failure sets (docs/method.md §4.3): |A ∩ B| / |A|, the fraction of A's
/// failures that B also found. Not symmetric when |A| != |B|. NaN when A is
/// empty. Duplicate indices count once.
double Overlap(std::span<const std::size_t> a, std::span<const std::size_t> b);

/// Overlap of every pair of named failure sets.
struct OverlapMatrix {
  std::vector<std::string> names;  ///< the sets, in the order given
  std::vector<double> values;      ///< [n, n] row-major; see at()

  /// |S_row ∩ S_col| / |S_row|: the fraction of the row set's failures that the
  /// column set also found (NaN when the row set is empty).
  double at(std::size_t row, std::size_t col) const { return values[row * names.size() + col]; }
};

/// The overlap matrix over `sets` (docs/method.md §1: "as a matrix over all metrics").
/// The diagonal is 1 (NaN for an empty set).
OverlapMatrix ComputeOverlapMatrix(std::span<const FailureSet> sets);

/// The scenes of `in` found by none of `not_in` (the scenes one metric flags
/// and the others miss, e.g. GRM but not RM), sorted ascending, each once.
std::vector<std::size_t> OnlyIn(const FailureSet& in, std::span<const FailureSet> not_in);

/// Spearman rank correlation of x and y: the Pearson correlation of their
/// ranks, tied values taking the average of the ranks they span (1-based).
/// Pairs where x[i] or y[i] is NaN are dropped before ranking. NaN when fewer
/// than 2 pairs remain or either ranking has zero variance (all tied).
/// Throws InvalidInput when x.size() != y.size().
double SpearmanCorrelation(std::span<const double> x, std::span<const double> y);

}  // namespace hindsight
