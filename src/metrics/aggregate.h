// Scene aggregates of per-replan values (docs/method.md §1, §4.3):
//     AvgReg = (1/|T|) sum_{t in T} v_t   (the mean, not the sum)
//     WstReg = max_{t in T} v_t
// where T is the set of replans that have a value. A replan without a value
// (e.g. ADE at a replan with no observed human) is NaN and is skipped; when no
// replan has a value, both aggregates are NaN (a missing cell of ScoreTable).
#pragma once

#include <span>

namespace hindsight {

/// Mean of the non-NaN values; NaN when there are none (empty or all NaN).
double MeanIgnoringNaN(std::span<const double> values);

/// Maximum of the non-NaN values; NaN when there are none (empty or all NaN).
double MaxIgnoringNaN(std::span<const double> values);

/// Both scene aggregates of one metric.
struct StepAggregate {
  double avg = 0.0;  ///< AvgReg: mean over the replans with a value (NaN if none)
  double wst = 0.0;  ///< WstReg: max over the replans with a value (NaN if none)
  int count = 0;     ///< number of replans with a value (non-NaN)
};

/// AvgReg and WstReg of per-replan values (NaN = no value at that replan).
StepAggregate AggregateSteps(std::span<const double> per_step);

}  // namespace hindsight
