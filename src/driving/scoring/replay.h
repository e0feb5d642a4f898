// Replays one replanning step of a deployment in hindsight (docs/method.md §1): every
// candidate's reward against what the humans really did, their Luce-Shepard
// probabilities, and the regret of the executed candidate. The scorer reduces
// these to scores; the report module draws them. One implementation for both.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/reward/reward.h"
#include "metrics/displacement.h"
#include "metrics/regret.h"

namespace hindsight {

/// How a replan is replayed.
struct ReplayOptions {
  double beta = 1.0;  ///< Luce-Shepard rationality, 1 / reward units (finite, >= 0)
  /// How the rewards are computed (Reward::EvaluateAt): float32 kernel by
  /// default, float64, or the slow float64 reference.
  RewardPrecision precision = RewardPrecision::kFloat32;
  /// Also the executed candidate's reward in float64
  /// (ReplanReplay::executed_reward_float64): what a comparison with rewards
  /// the planner logged in float64 needs (TRFD's strict ">" against
  /// Replan::predicted_rewards, where a mode equal to what happened gives an
  /// equal reward).
  bool executed_in_float64 = false;

  /// Empty when valid, else "beta = -1: must be finite and >= 0".
  std::string Validate() const;
};

/// The observed futures of the non-ego agents over replan `r`'s horizon, in
/// Deployment::agents order with the ego left out: futures[j] belongs to
/// agent j (j < ego) or j + 1 (j >= ego); row h is the agent's state at
/// r.step + h + 1, like the candidates' rows, masked where unobserved.
/// `ego` is d.ego_index().
std::vector<AgentFuture> ObservedFutures(const Deployment& d, const Replan& r, int ego);
/// The same into `*futures`, reusing its memory (the scorer's inner loop).
void ObservedFutures(const Deployment& d, const Replan& r, int ego,
                     std::vector<AgentFuture>* futures);

/// What one replan looks like in hindsight.
struct ReplanReplay {
  /// r_k = R(a_k, observed futures, ego state at the step, map), reward units; [K].
  std::vector<double> rewards;
  /// P(a_k) = exp(beta r_k) / sum_j exp(beta r_j) (ChoiceProbabilities); [K], sums to 1.
  std::vector<double> probabilities;
  /// RM, GRM, executed and hindsight-best index (ties to the lowest), r_exec,
  /// r_best, p_exec, p_best, as ComputeRegret gives them.
  RegretResult regret;
  /// R(a_executed) by Reward::Evaluate (float64; rewards[executed] itself
  /// when the precision is not float32); NaN unless
  /// ReplayOptions::executed_in_float64.
  double executed_reward_float64 = std::numeric_limits<double>::quiet_NaN();
};

/// Creates the reward named in the log (d.reward). Throws InvalidInput
/// "<origin>: scene "<id>": reward.name = ..." for an unregistered reward or
/// a bad parameter; `origin` (the scene's file, may be empty) prefixes it.
std::unique_ptr<Reward> CreateSceneReward(const Deployment& d, const std::string& origin = "");

/// Replays replan `r` of `d`: rewards of its K candidates against the observed
/// futures (ObservedFutures), their choice probabilities and the regret.
/// `reward` is the scene's reward (CreateSceneReward), `lanes` a LaneLocator
/// over d.map, both built once per scene by the caller. Preconditions: `d` is
/// valid (ValidateDeployment) and `r` one of its replans. Throws InvalidInput
/// for invalid options (message names the field and value).
ReplanReplay ReplayReplan(const Deployment& d, const Replan& r, const Reward& reward,
                          const LaneLocator& lanes, const ReplayOptions& options);

/// ReplayReplan for every replan of `d`, in order (builds the reward and lane
/// locator once). Throws InvalidInput as CreateSceneReward and ReplayReplan do.
std::vector<ReplanReplay> ReplayScene(const Deployment& d, const ReplayOptions& options,
                                      const std::string& origin = "");

/// The displacement errors of one human's predicted modes at one replan.
struct HumanReplanDisplacement {
  int agent = -1;  ///< index into Deployment::agents
  HumanDisplacement displacement;
};

/// ADE / FDE (docs/method.md §4.3) of every human of replan `r` that has predictions
/// and at least one observed row in the horizon, in r.predictions order: the
/// predicted modes against the agent's observed rows at r.step + 1 .. r.step
/// + H; minADE_k / minFDE_k over the `k` most probable modes (k >= 1).
/// Preconditions: `d` is valid and `r` one of its replans. Throws InvalidInput
/// when k < 1.
std::vector<HumanReplanDisplacement> HumanDisplacements(const Deployment& d, const Replan& r,
                                                        int k);

/// The per-replan ADE / FDE: the mean of HumanDisplacements over the humans
/// (MeanOverHumans); nullopt when no human has a value.
std::optional<DisplacementErrors> ReplanDisplacement(const Deployment& d, const Replan& r, int k);

}  // namespace hindsight
