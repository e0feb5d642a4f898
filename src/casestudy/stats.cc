#include "casestudy/stats.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "core/error.h"
#include "core/random.h"

namespace hindsight::casestudy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Relative tolerance of the sign-flip comparison (times max|d|).
constexpr double kTieTolerance = 1e-12;

void RequireFinite(std::span<const double> v, const char* function, const char* name) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]))
      ThrowInvalid("{}: {}[{}] = {}: must be finite", function, name, i, v[i]);
  }
}

double Mean(std::span<const double> v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

/// Quantile q in [0, 1] of `sorted` (non-empty, ascending), linearly
/// interpolated at position q · (size − 1).
double Quantile(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

}  // namespace

MeanStd MeanAndStd(std::span<const double> v) {
  MeanStd r{kNaN, kNaN, static_cast<int>(v.size())};
  if (v.empty()) return r;
  r.mean = Mean(v);
  if (v.size() < 2) return r;
  double ss = 0.0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return r;
}

double PercentChange(double value, double base) {
  if (base == 0.0) return kNaN;
  return 100.0 * (value - base) / base;
}

std::uint64_t DistinctResamples(int n) {
  if (n < 0) ThrowInvalid("DistinctResamples: n = {}: must be >= 0", n);
  // C(n − 1 + k, k) for k = 1..n; each step is exact in integers and the
  // sequence never decreases, so the first overflow saturates.
  __extension__ using U128 = unsigned __int128;
  U128 c = 1;
  for (int k = 1; k <= n; ++k) {
    c = c * static_cast<U128>(n - 1 + k) / static_cast<U128>(k);
    if (c > std::numeric_limits<std::uint64_t>::max()) {
      return std::numeric_limits<std::uint64_t>::max();
    }
  }
  return static_cast<std::uint64_t>(c);
}

BootstrapCi PairedBootstrapMeanDiff(std::span<const double> a, std::span<const double> b,
                                    int resamples, std::uint64_t seed, double level) {
  constexpr const char* kFn = "PairedBootstrapMeanDiff";
  if (a.size() != b.size()) {
    ThrowInvalid("{}: a.size() = {}, b.size() = {}: must be equal (one value per scene)", kFn,
                 a.size(), b.size());
  }
  if (a.empty()) ThrowInvalid("{}: no scenes: needs n >= 1", kFn);
  if (resamples < 1) ThrowInvalid("{}: resamples = {}: must be >= 1", kFn, resamples);
  if (!(level > 0.0 && level < 1.0)) ThrowInvalid("{}: level = {}: must be in (0, 1)", kFn, level);
  RequireFinite(a, kFn, "a");
  RequireFinite(b, kFn, "b");

  const std::size_t n = a.size();
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = a[i] - b[i];

  BootstrapCi r;
  r.estimate = Mean(d);
  r.resamples = resamples;

  Rng rng(seed);
  std::vector<int> count(n);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& mean : means) {
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t j = 0; j < n; ++j) ++count[rng.Below(n)];
    // Summing by ascending scene index is the sorted-index sum.
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < count[i]; ++c) sum += d[i];
    }
    mean = sum / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  r.distinct_outcomes = 1;
  for (std::size_t i = 1; i < means.size(); ++i) {
    if (means[i] != means[i - 1]) ++r.distinct_outcomes;
  }
  r.low = Quantile(means, (1.0 - level) / 2.0);
  r.high = Quantile(means, (1.0 + level) / 2.0);
  r.testable = r.distinct_outcomes >= kMinDistinctOutcomes;
  return r;
}

PermutationTest SignFlipTestLess(std::span<const double> d, std::uint64_t seed, int monte_carlo) {
  constexpr const char* kFn = "SignFlipTestLess";
  if (d.empty()) ThrowInvalid("{}: no differences: needs n >= 1", kFn);
  if (monte_carlo < 1) ThrowInvalid("{}: monte_carlo = {}: must be >= 1", kFn, monte_carlo);
  RequireFinite(d, kFn, "d");

  const std::size_t n = d.size();
  PermutationTest r;
  r.n = static_cast<int>(n);
  r.statistic = Mean(d);
  double max_abs = 0.0;
  for (double x : d) max_abs = std::max(max_abs, std::abs(x));
  const double threshold = r.statistic + kTieTolerance * max_abs;

  // Mean of d with d_i flipped where flip(i) is true, summed in index order.
  auto flipped_mean = [&](auto flip) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += flip(i) ? -d[i] : d[i];
    return sum / static_cast<double>(n);
  };

  if (n <= static_cast<std::size_t>(kMaxExactSignFlipN)) {
    const std::uint64_t vectors = std::uint64_t{1} << n;
    std::uint64_t counted = 0;
    for (std::uint64_t s = 0; s < vectors; ++s) {
      if (flipped_mean([s](std::size_t i) { return ((s >> i) & 1U) != 0; }) <= threshold) {
        ++counted;
      }
    }
    r.exact = true;
    r.p_value = static_cast<double>(counted) / static_cast<double>(vectors);
    r.min_p = 1.0 / static_cast<double>(vectors);
    return r;
  }

  Rng rng(seed);
  std::vector<std::uint64_t> words((n + 63) / 64);
  std::int64_t counted = 0;
  for (int m = 0; m < monte_carlo; ++m) {
    for (std::uint64_t& w : words) w = rng.Next();
    const bool hit = flipped_mean([&words](std::size_t i) {
                       return ((words[i / 64] >> (i % 64)) & 1U) != 0;
                     }) <= threshold;
    if (hit) ++counted;
  }
  r.exact = false;
  r.p_value = static_cast<double>(1 + counted) / static_cast<double>(1 + monte_carlo);
  r.min_p = 1.0 / static_cast<double>(1 + monte_carlo);
  return r;
}

double SmallestAttainableP(int n) {
  if (n < 0) ThrowInvalid("SmallestAttainableP: n = {}: must be >= 0", n);
  return std::ldexp(1.0, -n);
}

}  // namespace hindsight::casestudy
