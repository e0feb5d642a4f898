// `hindsight score` over the ranks of a Communicator: each rank scores a
// contiguous block of the scenes with its own threads, and rank 0 gathers the
// rows, so its tables are identical to those of one process (docs/cli.md,
// "Across machines").
#pragma once

#include "distributed/communicator.h"
#include "driving/log/scene_source.h"
#include "driving/scoring/scorer.h"

namespace hindsight {

/// ScoreScenes over the ranks of `comm`. The scenes are split into
/// comm.size() contiguous blocks of about equal cost (SplitByCost of
/// source.Costs(), equal counts when the source has none); rank r scores
/// block r on options.threads workers and sends its rows to rank 0, which
/// fills `table` (and `steps` when options.keep_steps and steps != nullptr)
/// in source order: bit-identical to ScoreScenes on one process, whatever
/// comm.size() and the threads. Other ranks leave `table` and `steps`
/// untouched. Every rank must open the same source. The summary on rank 0
/// counts every rank's scenes and evaluations; seconds is its wall time from
/// the start to the last row gathered, threads the workers per rank.
/// `progress` (rank 0 only) shows rank 0's own block. Throws as ScoreScenes
/// does, and InvalidInput when a rank sent rows that do not fit.
ScoreSummary ScoreScenesAcrossRanks(SceneSource& source, const ScoreOptions& options,
                                    Communicator& comm, ScoreTable* table, StepTable* steps,
                                    bool progress);

}  // namespace hindsight
