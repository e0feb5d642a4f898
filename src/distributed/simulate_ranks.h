// `hindsight simulate` over the ranks of a Communicator: scene i of the suite
// runs on rank i % size with that rank's threads, and every finished scene
// travels to rank 0, which hands them to its sink in suite order, so a store
// it writes is byte-identical to one process's (docs/cli.md, "Across
// machines").
#pragma once

#include <functional>
#include <string>

#include "distributed/communicator.h"
#include "driving/sim/suite_runner.h"

namespace hindsight {

/// SimulateSuite over the ranks of `comm`. Rank r simulates the scenes i with
/// i % comm.size() == r on `threads` workers (one predictor each from
/// `factory`) and sends each finished log to rank 0. On rank 0, `sink`
/// receives the log of every scene not skipped, serialised and in increasing
/// scene index, exactly as SimulateSuite's sink would on one process.
/// `skip(id)` must answer the same on every rank (e.g. the ids rank 0 found in
/// its store, Broadcast to the others); rank 0 asks it for the other ranks'
/// scenes too, to know which to wait for. Only rank 0 calls `sink` and draws
/// `progress` (over the whole suite; may be null). The summary on rank 0
/// covers every rank: scenes of the suite, simulated, skipped, scene and
/// planner seconds summed; seconds is rank 0's wall time, threads per rank;
/// sink_seconds the time rank 0 spent decoding received scenes and in `sink`
/// (not waiting for them), received_bytes what it received.
/// Other ranks return their own share's summary. Throws as SimulateSuite
/// does, and InvalidInput when a rank's message does not fit.
SuiteSummary SimulateSuiteAcrossRanks(const SuiteOptions& suite, const SimulationOptions& options,
                                      const PredictorFactory& factory, int threads,
                                      const std::function<bool(const std::string& id)>& skip,
                                      const std::function<void(Deployment&& log)>& sink,
                                      Communicator& comm, Progress* progress);

}  // namespace hindsight
