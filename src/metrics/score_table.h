// Scores are a table: scene x (metric, variant) -> value, with the parameters
// that produced it (docs/method.md §4). Missing values (a metric that has nothing to
// measure in a scene, e.g. ADE without predictions) are NaN.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace hindsight {

/// The parameters a score table was computed with.
struct ScoreParams {
  double beta = 1.0;                            ///< Luce-Shepard rationality of GRM
  int min_k = 5;                                ///< k of minADE_k / minFDE_k
  double trfd_p = 0.2;                          ///< TRFD flags a step when q > 1 - p
  std::string metrics = "grm,rm,ade,fde,trfd";  ///< what was asked for
  std::string source;                           ///< the store or files that were scored
  bool operator==(const ScoreParams&) const = default;
};

/// Column names of the per-scene table. `_avg` is the mean over replans
/// (AvgReg), `_wst` the worst replan (WstReg); ADE/FDE use the most likely
/// mode, minADE/minFDE the best of the k most probable modes.
namespace columns {
inline constexpr const char* kReplans = "replans";
inline constexpr const char* kGrmAvg = "grm_avg";
inline constexpr const char* kGrmWst = "grm_wst";
inline constexpr const char* kRmAvg = "rm_avg";
inline constexpr const char* kRmWst = "rm_wst";
inline constexpr const char* kAdeAvg = "ade_avg";
inline constexpr const char* kAdeWst = "ade_wst";
inline constexpr const char* kFdeAvg = "fde_avg";
inline constexpr const char* kFdeWst = "fde_wst";
inline constexpr const char* kMinAdeAvg = "minade_avg";
inline constexpr const char* kMinAdeWst = "minade_wst";
inline constexpr const char* kMinFdeAvg = "minfde_avg";
inline constexpr const char* kMinFdeWst = "minfde_wst";
inline constexpr const char* kTrfdMaxQ = "trfd_maxq";  ///< ranking score: max q over replans
inline constexpr const char* kTrfdFlag = "trfd_flag";  ///< 1 when any replan is flagged, else 0
}  // namespace columns

/// A scene x column table of doubles (NaN = not available).
struct ScoreTable {
  ScoreParams params;
  std::vector<std::string> columns;
  std::vector<std::string> scenes;
  std::vector<double> values;  ///< [scenes.size(), columns.size()] row-major

  double at(std::size_t scene, std::size_t column) const {
    return values[scene * columns.size() + column];
  }
  /// Index of a column, or -1.
  int FindColumn(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i);
    return -1;
  }
  bool operator==(const ScoreTable& o) const;  // NaN == NaN here
};

inline bool ScoreTable::operator==(const ScoreTable& o) const {
  if (!(params == o.params && columns == o.columns && scenes == o.scenes &&
        values.size() == o.values.size()))
    return false;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const bool a = std::isnan(values[i]), b = std::isnan(o.values[i]);
    if (a != b || (!a && values[i] != o.values[i])) return false;
  }
  return true;
}

/// Per-replan values, the long table `--steps` writes: one row per
/// (scene, replan), same NaN convention.
struct StepTable {
  std::vector<std::string> columns;  ///< after the key columns scene, replan, step
  std::vector<std::string> scenes;   ///< scene id of each row
  std::vector<int> replan;           ///< replan index within its scene
  std::vector<std::int64_t> step;    ///< simulation step of the replan
  std::vector<double> values;        ///< [rows, columns.size()] row-major
};

}  // namespace hindsight
