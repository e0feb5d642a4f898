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

}  // namespace hindsight
