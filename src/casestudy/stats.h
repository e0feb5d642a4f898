// Statistics of the fine-tuning case study (`hindsight casestudy`): summary
// statistics over scenes, the paired bootstrap confidence interval of a mean
// difference, and the one-sided paired sign-flip permutation test. Every
// input is one value per scene (replicates of a scene already averaged by the
// caller); every random draw comes from an explicit seed (core/random.h), so
// results replay bit for bit.
#pragma once

#include <cstdint>
#include <span>

namespace hindsight::casestudy {

/// Mean and sample standard deviation of a set of values.
struct MeanStd {
  double mean = 0.0;  ///< Σ v_i / n; NaN when n = 0
  double std = 0.0;   ///< sqrt(Σ (v_i − mean)² / (n − 1)) (ddof = 1); NaN when n < 2
  int n = 0;          ///< number of values
};

/// Mean and sample standard deviation (ddof = 1) of `v`, summed in index
/// order. A NaN in `v` propagates to the result; never throws.
MeanStd MeanAndStd(std::span<const double> v);

/// Relative change in percent, 100 · (value − base) / base (negative when
/// `value` is below `base`); NaN when base == 0.
double PercentChange(double value, double base);

/// Fewest distinct resample means a bootstrap needs before its interval is
/// reported as a test (BootstrapCi::testable).
inline constexpr int kMinDistinctOutcomes = 20;

/// A paired bootstrap percentile interval.
struct BootstrapCi {
  double estimate = 0.0;      ///< mean(d), d_i = a_i − b_i
  double low = 0.0;           ///< lower end of the percentile interval
  double high = 0.0;          ///< upper end of the percentile interval
  int resamples = 0;          ///< resamples drawn (as asked)
  int distinct_outcomes = 0;  ///< distinct resample means observed (exact comparison)
  bool testable = false;      ///< distinct_outcomes >= kMinDistinctOutcomes
};

/// Number of distinct bootstrap resamples (multisets of size n drawn from n
/// scenes), C(2n − 1, n); saturates at UINT64_MAX. DistinctResamples(0) = 1.
/// This bounds BootstrapCi::distinct_outcomes (e.g. 10 for n = 3).
/// Throws InvalidInput when n < 0.
std::uint64_t DistinctResamples(int n);

/// Paired bootstrap over scenes of mean(a − b).
///
/// d_i = a_i − b_i for the n scenes; estimate = mean(d). With one
/// Rng(seed), each of the `resamples` resamples draws n scene indices with
/// replacement (rng.Below(n) each, in order) and takes the mean of d over
/// them, summed in ascending index order (so equal multisets give bit-equal
/// means). low / high are the (1 − level)/2 and (1 + level)/2 quantiles of
/// the resample means, linearly interpolated between order statistics
/// (position q · (resamples − 1) in the sorted means; numpy's default).
///
/// Throws InvalidInput when a.size() != b.size(), n = 0, resamples < 1,
/// level is not in (0, 1), or a value is not finite.
BootstrapCi PairedBootstrapMeanDiff(std::span<const double> a, std::span<const double> b,
                                    int resamples, std::uint64_t seed, double level = 0.95);

/// Result of a permutation test.
struct PermutationTest {
  double p_value = 1.0;    ///< one-sided p-value
  double statistic = 0.0;  ///< the observed statistic, mean(d)
  double min_p = 1.0;      ///< smallest p-value this test could have returned
  bool exact = false;      ///< all 2^n sign vectors enumerated (else Monte Carlo)
  int n = 0;               ///< number of paired differences
};

/// Largest n for which SignFlipTestLess enumerates every sign vector.
inline constexpr int kMaxExactSignFlipN = 20;

/// One-sided paired sign-flip permutation test of H1: mean(d) < 0 (H0: each
/// d_i is symmetric about 0). The statistic is mean(d); a sign vector s
/// counts when mean(s · d) <= mean(d) + 1e-12 · max|d| (the tolerance keeps
/// ties that differ only by rounding). Means are summed in index order.
/// Zeros are kept (they flip to themselves).
///
/// n <= kMaxExactSignFlipN: exact; all 2^n sign vectors (bit i of the
/// vector's number set flips d_i), p = #counted / 2^n, min_p = 2^−n.
/// n > kMaxExactSignFlipN: `monte_carlo` = M random sign vectors from one
/// Rng(seed), each taking ceil(n / 64) rng.Next() words (bit i % 64 of word
/// i / 64 set flips d_i); p = (1 + #counted) / (1 + M), min_p = 1 / (1 + M).
///
/// Throws InvalidInput when d is empty, a value is not finite, or
/// monte_carlo < 1.
PermutationTest SignFlipTestLess(std::span<const double> d, std::uint64_t seed,
                                 int monte_carlo = 100000);

/// 2^−n: the smallest p-value an exact sign-flip test over n scenes can
/// reach (1 for n = 0). Throws InvalidInput when n < 0.
double SmallestAttainableP(int n);

}  // namespace hindsight::casestudy
