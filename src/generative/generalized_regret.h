// Generalized regret of a generative (reward-free) planner ("Not All Errors Are Made
// Equal", CoRL 2024): the planner's own likelihood of the robot's action given what
// the human really did, from S joint samples of the planner through the per-step KDE
// of generative/kde.h, P_k,t = P(a^R_k,t | â^H_t, ctx) for candidate k at step t and
// P_exec,t = P(â^R_t | â^H_t, ctx) for the executed action:
//     GRM_t = max(max_k P_k,t, P_exec,t) − P_exec,t   (the executed action counts)
//     scene = mean_t GRM_t (AvgReg, the paper's default), max_t GRM_t (WstReg)
// P is the Bayes conditional of box probabilities ±δ (GRM_t ∈ [0, 1]) or the
// conditional log-density clipped below at a floor (GRM_t in nats, >= 0).
// Candidates: a prespecified set of M robot trajectories [T, D_R], the same for every
// scene of a study. Reference (definitions, candidate sets): docs/method.md §1,
// "Generalized regret (GRM)".
#pragma once

#include <string>
#include <vector>

#include "generative/kde.h"
#include "generative/sampler.h"

namespace hindsight {

/// Which likelihood P_k,t generalized regret compares.
enum class RegretLikelihood {
  /// The Bayes conditional of box probabilities (StepKde / HumanConditional::
  /// RobotBoxProbability), in [0, 1]: the paper's GRM.
  kBoxProbability,
  /// max(log p(a^R | â^H), log_density_floor), nats (HumanConditional::
  /// RobotLogDensity, Trajectron++ style clipping).
  kLogDensity,
};

/// Options of ComputeGeneralizedRegret; the defaults are the paper's.
struct GeneralizedRegretOptions {
  KdeOptions kde;  ///< bandwidths (Scott by default)
  RegretLikelihood likelihood = RegretLikelihood::kBoxProbability;
  /// δ, the box half width in every joint dimension (each in its own units:
  /// rad for a heading, rad/s for a turn rate), finite and > 0. The paper: 0.1.
  double box_half_width = 0.1;
  /// Per-dimension half widths [D] (robot dims first), each finite and > 0;
  /// empty (the default) means box_half_width in every dimension. The size
  /// against D is checked by ComputeGeneralizedRegret.
  std::vector<double> box_half_widths;
  /// The floor of the clipped log-density (kLogDensity), nats, finite.
  double log_density_floor = kDefaultLogDensityFloor;
  /// A step is out of support when the observed human box probability
  /// P(B(â^H_t)) <= this, finite and >= 0 (HumanConditional::OutOfSupport).
  /// 0 flags only an underflowed denominator; the default 1e-12 also flags a
  /// human action about seven bandwidths from every sample. Flags never change
  /// the values (an underflowed conditional is 0 by definition).
  double min_support_probability = 1e-12;
  /// Empty when valid, else a message naming the field and its value.
  std::string Validate() const;
};

/// Index GeneralizedRegretStep::best takes when the executed action is (one
/// of) the most likely.
inline constexpr int kExecutedIsBest = -1;

/// One step of generalized regret.
struct GeneralizedRegretStep {
  double grm = 0.0;              ///< best_likelihood − exec_likelihood, >= 0
  double exec_likelihood = 0.0;  ///< P_exec,t ([0, 1]) or its clipped log-density (nats)
  double best_likelihood = 0.0;  ///< max(max_k P_k,t, P_exec,t), same units
  /// argmax_k P_k,t when a candidate is strictly more likely than the executed
  /// action (ties to the lower k), else kExecutedIsBest.
  int best = kExecutedIsBest;
  double human_box_probability = 1.0;  ///< P(B(â^H_t)), the Bayes denominator
  double human_log_density = 0.0;      ///< log p(â^H_t), nats (0 without human dims)
  bool out_of_support = false;         ///< human_box_probability <= min_support_probability
};

/// Generalized regret of one scene, with what was used.
struct GeneralizedRegretResult {
  std::vector<GeneralizedRegretStep> steps;  ///< [T]
  /// [T, M]: P_k,t of every candidate (same units as the steps' likelihoods).
  std::vector<double> candidate_likelihoods;
  std::vector<double> bandwidths;  ///< [T, D]: h_d of each step's KDE
  double avg = 0.0;                ///< mean_t GRM_t over all T steps (AvgReg)
  double wst = 0.0;                ///< max_t GRM_t (WstReg)
  /// mean_t GRM_t over the steps in support; NaN when every step is out of support.
  double avg_in_support = 0.0;
  int num_out_of_support = 0;  ///< steps flagged out_of_support
  int num_candidates = 0;      ///< M
  /// True when any step is out of support: the observed human trajectory
  /// leaves the planner's training support and its regret is not to be trusted.
  bool any_out_of_support() const { return num_out_of_support > 0; }
};

/// Generalized regret of the executed robot trajectory against the observed
/// human trajectory (see the file comment), from the planner's joint samples
/// drawn in the scene's context.
///
/// `samples`: [S, T, D] (valid). `candidates`: M >= 0 trajectories [T, D_R]
/// (M = 0 leaves the executed action as the only one: GRM = 0).
/// `executed_robot`: [T, D_R]. `observed_human`: [T, D_H] ([T, 0] with no
/// values when the samples have no human dims: then P is the robot marginal).
/// Throws InvalidInput when `options` fails Validate, box_half_widths does not
/// have D values, or an input is invalid or of the wrong shape; the message
/// names the argument, e.g. "candidates[3].horizon = 5: expected 6".
GeneralizedRegretResult ComputeGeneralizedRegret(const JointActionSamples& samples,
                                                 const std::vector<ActionTrajectory>& candidates,
                                                 const ActionTrajectory& executed_robot,
                                                 const ActionTrajectory& observed_human,
                                                 const GeneralizedRegretOptions& options = {});

}  // namespace hindsight
