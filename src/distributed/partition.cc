#include "distributed/partition.h"

#include <cmath>

#include "core/error.h"

namespace hindsight {

std::vector<std::size_t> SplitByCost(std::span<const double> costs, int parts) {
  if (parts < 1) ThrowInvalid("parts = {}: must be >= 1", parts);
  double total = 0.0;
  for (std::size_t i = 0; i < costs.size(); ++i) {
    if (!std::isfinite(costs[i]) || costs[i] < 0)
      ThrowInvalid("costs[{}] = {}: must be finite and >= 0", i, costs[i]);
    total += costs[i];
  }
  const std::size_t n = costs.size();
  std::vector<std::size_t> bounds(static_cast<std::size_t>(parts) + 1, n);
  bounds[0] = 0;
  if (total <= 0.0) {  // nothing known: equal counts, the larger blocks first
    for (int p = 1; p < parts; ++p)
      bounds[p] = n / parts * p + std::min<std::size_t>(static_cast<std::size_t>(p), n % parts);
    return bounds;
  }
  // Block p ends after the first item where the prefix sum reaches
  // (p + 1) / parts of the total (summed in item order: the same on every rank).
  double prefix = 0.0;
  int p = 0;
  for (std::size_t i = 0; i < n && p < parts - 1; ++i) {
    prefix += costs[i];
    while (p < parts - 1 && prefix >= total * (p + 1) / parts) bounds[++p] = i + 1;
  }
  return bounds;
}

}  // namespace hindsight
