// What a runtime monitor sees at a replan (docs/monitor.md): features of what
// the planner knows when it plans (the candidate set, the executed
// candidate, the predictions it used, the predicted rewards, the history of
// states up to the replan step), never the observed future; and, beside
// them, the hindsight labels and the baselines a monitor is compared with
// (GRM, TRFD's q, the hindsight ADE), which do use the observed future.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/progress.h"
#include "driving/log/deployment.h"
#include "driving/log/scene_source.h"
#include "driving/reward/reward.h"

namespace hindsight {

/// Every monitor feature, in table order (docs/monitor.md explains each):
///   cand_reward_std      std over the candidates of their expected predicted reward
///   pred_regret          max_k E[r_k] - E[r_exec], the executed candidate's margin to the best
///   pred_p_exec          Luce-Shepard P(a_exec) over the expected predicted rewards (beta)
///   pred_grm             max_k P(a_k) - P(a_exec) over the expected predicted rewards
///   mode_entropy         mean over the predicted humans of the entropy of their mode probabilities
///   (nats) endpoint_spread_m    mean over humans of the probability-weighted spread of the mode
///   endpoints min_gap_m            smallest predicted box gap (SAT) of the executed candidate to
///   any mode of any human min_gap_likely_m     the same under each human's most probable mode
///   ttc_s                time to the first predicted contact (gap <= 0) under any mode; H dt_s
///   when none predicted_reward_std std of the logged predicted_rewards (TRFD's predicted
///   distribution) predicted_reward_mean mean of the logged predicted_rewards runtime_ade_m ADE of
///   the latest earlier replan whose horizon has fully elapsed recent_ade_m         ADE of the
///   previous replan over its rows observed by now ego_speed_mps        the ego's speed at the
///   replan step humans               number of humans with predictions
const std::vector<std::string>& MonitorFeatureNames();

/// Index of `name` in MonitorFeatureNames(), or -1.
int MonitorFeatureIndex(const std::string& name);

/// How the features are computed.
struct FeatureOptions {
  /// Luce-Shepard rationality of pred_p_exec and pred_grm, and of the GRM
  /// labels (1 / reward units, finite, >= 0).
  double beta = 1.0;
  /// Rewards of the candidates under the predicted modes and of the hindsight
  /// replay (float32 kernel by default).
  RewardPrecision precision = RewardPrecision::kFloat32;
  int threads = 0;  ///< worker threads over scenes; 0 = all hardware threads

  /// Empty when valid, else "beta = -1: must be finite and >= 0".
  std::string Validate() const;
};

/// The features of replan `replan` of `d` (one per MonitorFeatureNames(),
/// NaN where a feature has no value, e.g. runtime_ade_m before any horizon
/// has elapsed, the prediction features of a replan without predictions).
/// Reads of `d` stop at the replan step: the agents' rows after
/// d.replans[replan].step never enter (the no-future-leak test changes them).
/// `reward` and `lanes` are the scene's (CreateSceneReward, LaneLocator).
/// Preconditions: `d` is valid, replan < d.replans.size().
std::vector<double> ReplanFeatures(const Deployment& d, std::size_t replan, const Reward& reward,
                                   const LaneLocator& lanes, const FeatureOptions& options);

/// One replan of a monitor data set: its features and, from hindsight, its
/// label and the baselines' scores.
struct MonitorRow {
  std::size_t scene = 0;  ///< index into MonitorDataset::scenes
  std::int64_t step = 0;  ///< simulation step of the replan
  std::vector<double> features;
  double grm = 0.0;  ///< hindsight GRM (the label is grm > the model's grm_threshold)
  /// TRFD's q (docs/method.md §4.3) of the replan; NaN without predicted_rewards.
  double trfd_q = std::numeric_limits<double>::quiet_NaN();
  /// ADE of the most likely mode against the observed future (hindsight, an
  /// oracle reference, not a runtime signal); NaN without predictions.
  double hindsight_ade_m = std::numeric_limits<double>::quiet_NaN();
};

/// One scene of a monitor data set.
struct MonitorScene {
  std::string id;
  double dt_s = 0.1;
  /// First step where the ego's box overlaps another agent's (both observed,
  /// SAT gap < 0), or -1 when it never does.
  std::int64_t first_collision_step = -1;
};

/// Replans of many scenes, with their features.
struct MonitorDataset {
  std::vector<std::string> feature_names;  ///< MonitorFeatureNames()
  std::vector<MonitorScene> scenes;
  std::vector<MonitorRow> rows;  ///< scene by scene, replans in log order
  std::size_t replans_without_predictions = 0;
};

/// First step where the ego's box overlaps another agent's box (SAT gap < 0,
/// both observed at that step), or -1.
std::int64_t FirstCollisionStep(const Deployment& d);

/// Builds the data set of every scene of `source`: features (ReplanFeatures),
/// hindsight GRM (the scorer's replay), TRFD's q and the hindsight ADE of
/// every replan. Scenes in source order whatever the thread count.
/// `progress` may be null. Throws InvalidInput for bad options or a scene
/// that cannot be scored; IoError from the source.
MonitorDataset BuildMonitorDataset(SceneSource& source, const FeatureOptions& options,
                                   Progress* progress);

}  // namespace hindsight
