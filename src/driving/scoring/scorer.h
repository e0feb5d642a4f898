// Scores deployment logs: for every replanning step, replays the candidate
// set against what the humans really did (docs/method.md §1), and reduces the
// per-step metrics to the per-scene table (docs/method.md §4.3).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/progress.h"
#include "driving/log/deployment.h"
#include "driving/log/scene_source.h"
#include "driving/reward/reward.h"
#include "metrics/score_table.h"

namespace hindsight {

/// Which metric families to compute.
struct MetricSet {
  bool grm = true;
  bool rm = true;
  bool ade = true;  ///< ADE and minADE_k
  bool fde = true;  ///< FDE and minFDE_k
  bool trfd = true;

  /// Parses "grm,rm,ade,fde,trfd" (any subset, any order, "all");
  /// throws InvalidInput naming an unknown metric.
  static MetricSet Parse(const std::string& list);
  std::string ToString() const;
  bool NeedsRewards() const { return grm || rm || trfd; }
};

struct ScoreOptions {
  MetricSet metrics;
  double beta = 1.0;    ///< Luce-Shepard rationality of GRM, 1 / reward units (>= 0)
  int min_k = 5;        ///< k of minADE_k / minFDE_k (>= 1)
  double trfd_p = 0.2;  ///< TRFD quantile, 0 < p < 1
  /// Rewards by the float32 kernel (default), in float64, or by the slow
  /// float64 reference (Reward::EvaluateAt, docs/method.md §4.2).
  RewardPrecision precision = RewardPrecision::kFloat32;
  bool keep_steps = false;  ///< also return the per-replan table
  /// Also the scene's closed-loop measures (Deployment::closed_loop) as the
  /// columns ClosedLoopColumns(), after the metrics' columns.
  bool closed_loop = false;
  int threads = 0;  ///< worker threads; 0 = all hardware threads

  /// Empty when valid, else "beta = -1: must be finite and >= 0".
  std::string Validate() const;
};

/// The per-scene closed-loop columns (ScoreOptions::closed_loop), from the
/// measures `hindsight simulate` stores in Deployment::closed_loop
/// (driving/sim/closed_loop.h, ClosedLoopMeasures; the stored name when it differs):
///   collision_cost       Σ over frames in contact of σ(−κ·d) (total_collision_cost)
///   frames_in_collision  frames where the ego box overlaps another's (count)
///   collision_severity   collision_cost / frames_in_collision (0 when none)
///   off_road_frames      frames where the ego centre is outside every lane (count)
///   progress_m           path length the ego drove (m)
///   min_separation_m     smallest box gap to any other agent (m; < 0 = overlap)
namespace columns {
inline constexpr const char* kCollisionCost = "collision_cost";
inline constexpr const char* kFramesInCollision = "frames_in_collision";
inline constexpr const char* kCollisionSeverity = "collision_severity";
inline constexpr const char* kOffRoadFrames = "off_road_frames";
inline constexpr const char* kProgressM = "progress_m";
inline constexpr const char* kMinSeparationM = "min_separation_m";
}  // namespace columns

/// The closed-loop columns in table order: collision_cost,
/// frames_in_collision, collision_severity, off_road_frames, progress_m,
/// min_separation_m.
std::vector<std::string> ClosedLoopColumns();

/// The closed-loop measures of `d`, one per ClosedLoopColumns(): NaN for a
/// measure the log does not have (all NaN for a log without closed_loop, e.g.
/// one imported from elsewhere; min_separation_m when the ego was alone).
std::vector<double> ClosedLoopValues(const Deployment& d);

/// The per-scene columns (metrics/score_table.h) that `metrics` produces, in
/// table order: replans, grm_*, rm_*, ade/minade_*, fde/minfde_*, trfd_*.
std::vector<std::string> SceneColumns(const MetricSet& metrics);
/// The per-scene columns ScoreDeployment and ScoreScenes produce for
/// `options`: SceneColumns(options.metrics), then ClosedLoopColumns() when
/// options.closed_loop.
std::vector<std::string> SceneColumns(const ScoreOptions& options);
/// The per-replan columns: grm, rm, r_exec, r_best, best, ade, minade, fde,
/// minfde, trfd_q, trfd_flag, top_agent, top_share (those the metrics need;
/// the last two with rm). top_agent is the log-based top contributor of the
/// replan's RM (driving/scoring/attribution.h TopContributor) as its index
/// in the log's agent list, top_share its fraction of RM; both NaN when RM =
/// 0, no agent has a positive share, or the reward is not `tpp`.
std::vector<std::string> StepColumns(const MetricSet& metrics);

/// The scores of one scene.
struct SceneScores {
  std::string scene;
  std::vector<double> values;       ///< one per SceneColumns(options), NaN = not available
  std::vector<std::int64_t> steps;  ///< simulation step of each replan (keep_steps)
  std::vector<double> step_values;  ///< [replans, StepColumns()] (keep_steps)
  std::uint64_t evaluations = 0;    ///< K x H x (non-ego agents), summed over replans
};

/// Scores one scene. The reward named in the log is created from the
/// registry. Throws InvalidInput for an unregistered reward or bad options;
/// `origin` (the scene's file, may be empty) prefixes such messages.
SceneScores ScoreDeployment(const Deployment& d, const ScoreOptions& options,
                            const std::string& origin = "");

/// What ScoreScenes did.
struct ScoreSummary {
  std::size_t scenes = 0;
  std::uint64_t evaluations = 0;
  double seconds = 0.0;
  int threads = 1;
};

/// Scores every scene of `source` on `options.threads` workers (scene-level
/// parallelism; rows in source order, identical whatever the thread count).
/// Fills `table` (and `steps` when options.keep_steps and steps != nullptr).
/// `progress` may be null.
ScoreSummary ScoreScenes(SceneSource& source, const ScoreOptions& options, ScoreTable* table,
                         StepTable* steps, Progress* progress);

}  // namespace hindsight
