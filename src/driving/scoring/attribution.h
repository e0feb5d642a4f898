// Whose error was it: the regret of one replanning step split by agent, from
// the log alone (docs/explain.md). The `tpp` reward is a sum over the other
// agents plus terms of the ego alone (docs/method.md §4.2):
//   r_k = ego_k + Σ_j c_{k,j},  c_{k,j} = −w_collision · (1/H) Σ_h σ(−κ·d(e_kh, o_jh))
//   ego_k = −w_lane·lane_k − w_control·control_k + w_progress·progress_k
// so RM = r_best − r_exec splits exactly into one interaction share per agent,
// c_{best,j} − c_{exec,j} (> 0: the executed plan came closer to j than the
// best one did), and three ego-only differences (lane, progress, control).
// GRM is not linear in the rewards; its attribution is by removal: agent j's
// interaction term taken out of every candidate's reward, the Luce
// probabilities recomputed, and how far GRM (and the mass on the executed
// candidate) moves. Units: reward units for the shares, probability for GRM.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/reward/reward.h"
#include "driving/scoring/replay.h"

namespace hindsight {

/// One agent's part in the regret of a replan.
struct AgentAttribution {
  int agent = -1;  ///< index into Deployment::agents (never the ego)
  /// c_{best,j} − c_{exec,j} (reward units, float64 exact): its additive share of RM.
  double rm_term = 0.0;
  /// rm_term / rm_from_terms: the agent's fraction of the regret (shares and
  /// the ego-only fractions sum to 1); NaN when RM = 0.
  double share = 0.0;
  /// GRM with this agent's interaction term removed from every candidate's
  /// reward, and the executed candidate's probability then.
  double grm_without = 0.0;
  double p_exec_without = 0.0;
  /// ADE / FDE of the most likely predicted mode (HumanDisplacements, k = 1);
  /// nullopt when the log has no prediction of it at this replan (or no
  /// observed row in the horizon).
  std::optional<double> ade_m, fde_m;
};

/// The regret of one replan, split (ExplainReplan).
struct ReplanAttribution {
  std::size_t replan = 0;  ///< index into Deployment::replans
  std::int64_t step = 0;
  /// What `score` reports for this replan at the options' precision
  /// (ReplayReplan): RM, GRM, executed and best index, r_exec, r_best, p_exec.
  RegretResult regret;
  /// The ego-only differences (best − executed, reward units, float64
  /// exact): −w_lane·Δlane, w_progress·Δprogress, −w_control·Δcontrol.
  double lane_term = 0.0, progress_term = 0.0, control_term = 0.0;
  /// Σ_j rm_term + lane_term + progress_term + control_term: RM of the exact
  /// float64 terms of the best and executed candidates. Equal to
  /// regret.rm within 1e-12 relative to max(1, |r_best|) at
  /// RewardPrecision::kReference (only the summation order differs), within
  /// the float32 kernel's 1e-5 otherwise.
  double rm_from_terms = 0.0;
  /// Every non-ego agent, by rm_term descending (ties to the lower index).
  std::vector<AgentAttribution> agents;
  /// Index into Deployment::agents of the agent with the largest positive
  /// rm_term (the log-based top contributor); -1 when RM = 0 or no agent has
  /// a positive term.
  int top_agent = -1;
  double top_share = 0.0;  ///< its share (NaN when top_agent = -1)
  /// The GRM-dominant contributor: the agent whose removal moves GRM most,
  /// max_j |GRM − grm_without_j| (ties to the lower index); -1 when no agent
  /// moves it at all.
  int grm_agent = -1;
  double grm_delta = 0.0;  ///< GRM − grm_without of that agent
};

/// True when `reward` is one ExplainReplan can split (the `tpp` reward).
bool IsDecomposable(const Reward& reward);

/// Options of ExplainReplan.
struct ExplainOptions {
  double beta = 1.0;  ///< Luce-Shepard rationality (finite, >= 0)
  /// The precision of the rewards behind regret and the GRM removal (as
  /// `score --precision`); the per-agent terms are always float64 exact.
  RewardPrecision precision = RewardPrecision::kFloat32;
  std::string Validate() const;
};

/// Splits the regret of replan `replan` of `d` (docs/explain.md). `reward`
/// is CreateSceneReward(d) and must be `tpp` (InvalidInput otherwise: "the
/// reward "x" is not a sum over agents"), `lanes` a LaneLocator over d.map.
/// Throws InvalidInput for a replan out of range or invalid options.
ReplanAttribution ExplainReplan(const Deployment& d, std::size_t replan, const Reward& reward,
                                const LaneLocator& lanes, const ExplainOptions& options);

/// The top contributor of replan `r` only (what `score --steps` stores):
/// index into d.agents and its share of RM; (-1, NaN) when RM = 0 or no
/// agent has a positive share. `regret` is the replan's regret as the
/// scorer computed it (its best and executed index); `reward` must be tpp,
/// `lanes` a LaneLocator over d.map. The same numbers as ExplainReplan's
/// top_agent and top_share.
std::pair<int, double> TopContributor(const Deployment& d, const Replan& r, const Reward& reward,
                                      const LaneLocator& lanes, const RegretResult& regret);

}  // namespace hindsight
