// How the scenes of a run are shared out over ranks.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace hindsight {

/// Splits items 0..costs.size()-1 into `parts` contiguous blocks of about
/// equal total cost: block p is [bounds[p], bounds[p + 1]) of the returned
/// parts + 1 bounds (bounds[0] = 0, bounds[parts] = costs.size()). Block p
/// ends at the first item whose cost prefix sum reaches p+1 parts of the
/// total, so each block's cost is within one item's cost of total / parts.
/// Costs must be finite and >= 0; all zero (or unknown, pass ones) gives
/// blocks of equal count. Deterministic: every rank computes the same split.
/// Throws InvalidInput when parts < 1 or a cost is negative or not finite.
std::vector<std::size_t> SplitByCost(std::span<const double> costs, int parts);

}  // namespace hindsight
