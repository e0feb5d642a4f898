// A scene's generalized regret over its replans, from their replays
// (replay.h): the scene aggregates of GRM and the replans that rank highest.
// What the replan pages show and a caller mining a scene's worst moments
// uses; pure functions, no drawing.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "driving/scoring/replay.h"
#include "metrics/aggregate.h"

namespace hindsight {

/// Indices of the `count` replans with the highest GRM (descending, ties to
/// the earlier replan); all of them when there are fewer, none for
/// count <= 0.
std::vector<std::size_t> TopGrmReplans(std::span<const ReplanReplay> replay, int count);

/// AvgReg and WstReg of the replans' GRM (AggregateSteps, docs/method.md
/// §1): the mean and the maximum over the replans, count = replay.size();
/// both NaN when there are no replans.
StepAggregate SummarizeGrm(std::span<const ReplanReplay> replay);

}  // namespace hindsight
