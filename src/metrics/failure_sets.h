// Failure sets and metric agreement over a score table (docs/method.md §1, §4.3):
// which column ranks each metric, the scenes each metric mines, and the
// overlap / rank-correlation matrices that compare them. This is what
// `hindsight mine` and `hindsight compare` print, available without the CLI
// (the case study reproduces the paper's overlap numbers from a ScoreTable).
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/mining.h"
#include "metrics/overlap.h"
#include "metrics/score_table.h"

namespace hindsight {

/// Which per-scene aggregate ranks a metric: the mean over replans (AvgReg,
/// column `<metric>_avg`, the paper's default) or the worst replan (WstReg,
/// column `<metric>_wst`).
enum class Aggregate { kMean, kWorst };

/// Parses "mean" or "worst". Throws InvalidInput naming the value otherwise
/// ("median: not an aggregate (known: mean, worst)").
Aggregate ParseAggregate(std::string_view text);

/// "mean" or "worst".
std::string_view AggregateName(Aggregate aggregate);

/// Every metric a score table can be mined and compared by, in the order
/// `compare` lists them.
inline constexpr std::array<std::string_view, 7> kRankingMetrics{"grm",    "rm",     "ade", "fde",
                                                                 "minade", "minfde", "trfd"};

/// The score-table column that ranks `metric`: `<metric>_avg` for
/// Aggregate::kMean, `<metric>_wst` for kWorst; TRFD always ranks by its max q
/// (`trfd_maxq`, the aggregate does not apply).
/// Throws InvalidInput naming the value when `metric` is not one of
/// kRankingMetrics ("nosuch: not a metric (known: grm, rm, ...)").
std::string RankingColumn(std::string_view metric, Aggregate aggregate);

/// Splits a comma-separated metric list ("grm, rm,trfd"): spaces and empty
/// items are dropped, the order is kept. Throws InvalidInput naming the first
/// item that is not one of kRankingMetrics.
std::vector<std::string> ParseMetricList(std::string_view text);

/// The values of one column, one per scene (NaN = no value).
/// Throws InvalidInput naming the column and the columns the table has when
/// it lacks `column` ("has no column fde_avg (it has: ...); score with the
/// metric first": callers prefix the table's file name).
std::vector<double> ScoreColumn(const ScoreTable& table, std::string_view column);

/// The metrics of kRankingMetrics that `table` has every column for under
/// `aggregate` (its ranking column; for TRFD also `trfd_flag`), in
/// kRankingMetrics order.
std::vector<std::string> AvailableMetrics(const ScoreTable& table, Aggregate aggregate);

/// One mined scene.
struct MinedScene {
  std::size_t index = 0;  ///< row of the scene in the score table
  double score = 0.0;     ///< its value in the ranking column
};

/// What MineTable found.
struct MineResult {
  std::string column;              ///< the ranking column used (RankingColumn)
  std::size_t num_scored = 0;      ///< scenes with a value in that column (N of --top)
  std::vector<MinedScene> scenes;  ///< the mined scenes, in rank order (highest first)
};

/// `hindsight mine`: the top scenes of `metric` by its ranking column
/// (MineTop: score descending, ties by scene id ascending, NaN never mined).
/// TRFD ranks by `trfd_maxq` here; its failure set in BuildFailureSets is the
/// flagged scenes instead. Throws InvalidInput for an unknown metric or a
/// table without the ranking column.
MineResult MineTable(const ScoreTable& table, std::string_view metric, const TopSpec& top,
                     Aggregate aggregate);

/// The failure set of each metric, named by the metric, in the order given:
/// a ranking metric's set is MineTop of its ranking column with `top`;
/// TRFD's set is the scenes it flags (MineFlagged of `trfd_flag`): it labels,
/// it does not rank, so `top` does not apply to it. Scene indices are rows of
/// `table`. Throws InvalidInput for an unknown metric or a missing column
/// (the message names the column).
/// Parses an "only in" spec `A-B[-C...]` (compare --only: the scenes in A's
/// failure set and in none of B, C, ...) into indices into `metrics`, A
/// first. Throws InvalidInput naming the spec: `grm-x: "x" is not one of
/// the compared metrics (grm, rm)` or `grm: expected A-B[-C...]`.
std::vector<std::size_t> ParseOnlySpec(std::string_view spec, std::span<const std::string> metrics);

std::vector<FailureSet> BuildFailureSets(const ScoreTable& table,
                                         std::span<const std::string> metrics, const TopSpec& top,
                                         Aggregate aggregate);

/// Rank correlation of every pair of metrics.
struct CorrelationMatrix {
  std::vector<std::string> names;  ///< the metrics, in the order given
  std::vector<double> values;      ///< [n, n] row-major; symmetric; see at()

  double at(std::size_t row, std::size_t col) const { return values[row * names.size() + col]; }
};

/// SpearmanCorrelation of the ranking columns (TRFD: `trfd_maxq`) of every
/// pair of `metrics`, over the scenes where both have a value (NaN when fewer
/// than 2 remain or one ranking is constant). Throws InvalidInput for an
/// unknown metric or a missing column.
CorrelationMatrix RankCorrelationMatrix(const ScoreTable& table,
                                        std::span<const std::string> metrics, Aggregate aggregate);

}  // namespace hindsight
