#include "metrics/displacement.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

double Distance(const Point2& a, const Point2& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

}  // namespace

std::optional<HumanDisplacement> ComputeDisplacement(std::span<const Point2> modes,
                                                     std::span<const double> probs,
                                                     std::span<const Point2> observed,
                                                     std::span<const std::uint8_t> observed_mask,
                                                     int k) {
  const std::size_t num_modes = probs.size();
  const std::size_t horizon = observed.size();
  if (num_modes == 0) ThrowInvalid("ComputeDisplacement: expected at least one mode, got none");
  if (k < 1) ThrowInvalid("ComputeDisplacement: expected k >= 1, got k = {}", k);
  if (observed_mask.size() != horizon) {
    ThrowInvalid(
        "ComputeDisplacement: expected observed_mask.size() == observed.size() = {}, got {}",
        horizon, observed_mask.size());
  }
  if (modes.size() != num_modes * horizon) {
    ThrowInvalid(
        "ComputeDisplacement: expected modes of shape [M, H] = [{}, {}] ({} points), got {} "
        "points",
        num_modes, horizon, num_modes * horizon, modes.size());
  }
  for (std::size_t m = 0; m < num_modes; ++m) {
    if (!std::isfinite(probs[m]) || probs[m] < 0.0) {
      ThrowInvalid("ComputeDisplacement: expected finite probabilities >= 0, got probs[{}] = {}", m,
                   probs[m]);
    }
  }

  int observed_rows = 0;
  std::size_t last = 0;
  for (std::size_t h = 0; h < horizon; ++h) {
    if (observed_mask[h] != 0) {
      ++observed_rows;
      last = h;
    }
  }
  if (observed_rows == 0) return std::nullopt;

  // Modes by probability descending, ties to the lower index (stable sort).
  std::vector<std::size_t> order(num_modes);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return probs[a] > probs[b]; });
  const std::size_t top_k = std::min(num_modes, static_cast<std::size_t>(k));

  auto ade = [&](std::size_t m) {
    double sum_m = 0.0;
    for (std::size_t h = 0; h < horizon; ++h) {
      if (observed_mask[h] != 0) sum_m += Distance(modes[m * horizon + h], observed[h]);
    }
    return sum_m / observed_rows;
  };
  auto fde = [&](std::size_t m) { return Distance(modes[m * horizon + last], observed[last]); };

  HumanDisplacement out;
  out.most_likely_mode = static_cast<int>(order[0]);
  out.observed_rows = observed_rows;
  out.last_observed_row = static_cast<int>(last);
  out.errors.ade_m = ade(order[0]);
  out.errors.fde_m = fde(order[0]);
  out.errors.min_ade_m = out.errors.ade_m;
  out.errors.min_fde_m = out.errors.fde_m;
  for (std::size_t i = 1; i < top_k; ++i) {
    out.errors.min_ade_m = std::min(out.errors.min_ade_m, ade(order[i]));
    out.errors.min_fde_m = std::min(out.errors.min_fde_m, fde(order[i]));
  }
  return out;
}

std::optional<DisplacementErrors> MeanOverHumans(std::span<const DisplacementErrors> per_human) {
  if (per_human.empty()) return std::nullopt;
  DisplacementErrors mean{0.0, 0.0, 0.0, 0.0};
  for (const DisplacementErrors& e : per_human) {
    mean.ade_m += e.ade_m;
    mean.fde_m += e.fde_m;
    mean.min_ade_m += e.min_ade_m;
    mean.min_fde_m += e.min_fde_m;
  }
  const double n = static_cast<double>(per_human.size());
  mean.ade_m /= n;
  mean.fde_m /= n;
  mean.min_ade_m /= n;
  mean.min_fde_m /= n;
  return mean;
}

}  // namespace hindsight
