#include "metrics/trfd.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/error.h"

namespace hindsight {

std::optional<TrfdResult> ComputeTrfd(std::span<const double> predicted_rewards, double r_exec,
                                      double p) {
  if (!(p > 0.0 && p < 1.0)) ThrowInvalid("ComputeTrfd: expected 0 < p < 1, got p = {}", p);
  if (!std::isfinite(r_exec)) {
    ThrowInvalid("ComputeTrfd: expected a finite realised reward, got r_exec = {}", r_exec);
  }
  if (predicted_rewards.empty()) return std::nullopt;
  std::size_t greater = 0;
  for (std::size_t i = 0; i < predicted_rewards.size(); ++i) {
    if (!std::isfinite(predicted_rewards[i])) {
      ThrowInvalid("ComputeTrfd: expected finite predicted rewards, got predicted_rewards[{}] = {}",
                   i, predicted_rewards[i]);
    }
    if (predicted_rewards[i] > r_exec) ++greater;
  }
  TrfdResult out;
  out.predicted = static_cast<int>(predicted_rewards.size());
  out.q = static_cast<double>(greater) / static_cast<double>(predicted_rewards.size());
  out.flagged = out.q > 1.0 - p;
  return out;
}

std::optional<TrfdScene> AggregateTrfd(std::span<const TrfdResult> per_replan) {
  if (per_replan.empty()) return std::nullopt;
  TrfdScene out;
  for (const TrfdResult& r : per_replan) {
    out.max_q = std::max(out.max_q, r.q);
    if (r.flagged) ++out.flagged_replans;
    ++out.replans;
  }
  out.flagged = out.flagged_replans > 0;
  return out;
}

std::vector<double> EquallyWeightedSamples(std::span<const double> values,
                                           std::span<const double> weights, int samples) {
  if (values.empty() || values.size() != weights.size())
    ThrowInvalid("EquallyWeightedSamples: {} values but {} weights: need the same number, >= 1",
                 values.size(), weights.size());
  if (samples < 1) ThrowInvalid("EquallyWeightedSamples: samples = {}: must be >= 1", samples);
  double total = 0.0;
  for (std::size_t m = 0; m < weights.size(); ++m) {
    if (!std::isfinite(weights[m]) || weights[m] < 0.0)
      ThrowInvalid("EquallyWeightedSamples: weights[{}] = {}: must be finite and >= 0", m,
                   weights[m]);
    total += weights[m];
  }
  const std::size_t n = values.size();
  std::vector<int> count(n, 0);
  std::vector<double> remainder(n, 0.0);
  int assigned = 0;
  if (total <= 0.0) {
    count[0] = samples;
    assigned = samples;
  } else {
    for (std::size_t m = 0; m < n; ++m) {
      const double exact = samples * weights[m] / total;
      count[m] = static_cast<int>(std::floor(exact));
      remainder[m] = exact - count[m];
      assigned += count[m];
    }
  }
  while (assigned < samples) {  // largest remainder, ties to the lower mode
    const auto m = static_cast<std::size_t>(std::max_element(remainder.begin(), remainder.end()) -
                                            remainder.begin());
    ++count[m];
    remainder[m] = -1.0;
    ++assigned;
  }
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(samples));
  for (std::size_t m = 0; m < n; ++m) out.insert(out.end(), count[m], values[m]);
  return out;
}

}  // namespace hindsight
