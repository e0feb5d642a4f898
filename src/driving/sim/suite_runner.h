// Runs a scenario suite in closed loop on several workers (scene-level
// parallelism), handing finished scenes to a sink in scene order.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "core/progress.h"
#include "driving/prediction/predictor.h"
#include "driving/scenarios/scenarios.h"
#include "driving/sim/closed_loop.h"

namespace hindsight {

/// What SimulateSuite did.
struct SuiteSummary {
  int scenes = 0;                  ///< scenes in the suite
  int simulated = 0;               ///< scenes run now
  int skipped = 0;                 ///< scenes the caller already had
  double seconds = 0.0;            ///< wall time
  double simulated_seconds = 0.0;  ///< scene time simulated (s)
  double planner_seconds = 0.0;    ///< summed over workers
  /// Wall time spent handing scenes to the sink (SimulateSuiteAcrossRanks,
  /// rank 0: decoding the other ranks' scenes included, waiting for them
  /// not); 0 from SimulateSuite.
  double sink_seconds = 0.0;
  /// Bytes rank 0 received from the other ranks (SimulateSuiteAcrossRanks).
  double received_bytes = 0.0;
  int threads = 1;
};

/// Simulates scenes 0..suite.scenes-1 of `suite`, skipping those for which
/// `skip(id)` is true, with one predictor per worker from `factory`.
/// `sink(result)` receives each finished scene on the calling thread's
/// behalf, serialised and in increasing scene index (a scene waits for the
/// earlier ones in flight), so a store written by the sink has the same order
/// whatever the thread count; a killed run loses only scenes in flight or
/// waiting for them. Exceptions from a scene or the sink stop the run and are
/// rethrown (the lowest scene index's). `progress` may be null.
/// `part` of `parts` (0 <= part < parts) runs only the scenes i with
/// i % parts == part, the share of one rank of several (distributed/
/// simulate_ranks.h); summary.scenes then counts that share.
SuiteSummary SimulateSuite(const SuiteOptions& suite, const SimulationOptions& options,
                           const PredictorFactory& factory, int threads,
                           const std::function<bool(const std::string& id)>& skip,
                           const std::function<void(SimulationResult&& result)>& sink,
                           Progress* progress, int part = 0, int parts = 1);

}  // namespace hindsight
