// Generalized regret of social-navigation deployments (`hindsight socialnav
// score`): for each logged deployment the planner's samples are redrawn from
// the logged seed (bit-exact replay, checked against the logged digest) and
// generative/generalized_regret.h scores the executed robot plan against the
// observed human:
//     GRM_t = max_k P(a^R_k,t | â^H_t, δ, g^R) − P(â^R_t | â^H_t, δ, g^R)
// per step, averaged over the 6 steps (grm_avg) and the worst step (grm_wst).
//
// Candidates (the prespecified set of the max):
//   - kSamples (default): the planner's own S robot trajectories
//     (RobotTrajectories): what the planner itself proposed in that context.
//   - kGrid: N = ceil(2π / δ) constant headings evenly spaced on the circle,
//     φ_k = −π + 2π (k + 1) / N, k = 0..N−1 (so in (−π, π]), each held over
//     the horizon (ConstantActionGrid); because the max is per step this is a
//     grid of per-step headings, spaced ≤ δ so that every heading is within
//     δ/2 of one (δ = 0.1: N = 63, 0.0997 rad apart).
//
// Support. A step is out of the planner's support when the observed human
// action's box probability P(B(â^H_t)) is at most min_support_probability
// (1e-12 by default, about seven bandwidths from every sample): the Bayes
// conditional there rests on kernel tails or is 0 by definition. A deployment
// with any such step is flagged out_of_support — the planner's training
// support, the paper's stated limitation — and its regret is not to be
// trusted: the summaries leave it out of their GRM statistics and report the
// flagged fraction instead.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/progress.h"
#include "generative/generalized_regret.h"
#include "metrics/score_table.h"
#include "socialnav/study/format.h"

namespace hindsight::socialnav::study {

/// Which robot trajectories the max of generalized regret runs over.
enum class CandidateSet {
  kSamples,  ///< the planner's own samples (file comment)
  kGrid,     ///< HeadingGrid(δ)
};

/// "samples" / "grid".
std::string_view ToString(CandidateSet set);
/// Parses "samples" / "grid"; throws InvalidInput naming the value otherwise.
CandidateSet ParseCandidateSet(std::string_view name);

/// Options of scoring; the defaults are the paper's.
struct NavScoreOptions {
  /// δ (box_half_width, 0.1 rad), the KDE's bandwidths (Scott), the
  /// likelihood (box probability; or the clipped log-density) and
  /// min_support_probability (1e-12).
  GeneralizedRegretOptions regret;
  CandidateSet candidates = CandidateSet::kSamples;
  /// Compare the redrawn samples' digest with the logged one (ReplaySamples).
  bool check_replay = true;

  /// Empty when valid, else "regret.box_half_width = 0: must be finite and > 0";
  /// per-dimension box half widths, when given, must be 2 (robot, human).
  std::string Validate() const;
  /// The parameters as "candidates=samples delta=0.1 bandwidth=scott
  /// likelihood=box min_support=1e-12" (the score files' source line).
  std::string Describe() const;
};

/// The kGrid candidates for box half width δ (file comment). Throws
/// InvalidInput unless δ is finite and > 0 and horizon >= 1.
std::vector<ActionTrajectory> HeadingGrid(double box_half_width, int horizon);

/// The planner's samples of `d`, redrawn: planner.Sample(context, S,
/// Rng(sample_seed)). With `check`, their SamplesDigest must be the logged
/// one, else InvalidInput "deployment \"<id>\": the planner's samples do not
/// replay (digest ... != logged ...): score with the planner that simulated it
/// (planner.spec = \"...\")". Throws InvalidInput when the planner does not
/// fit the world.
JointActionSamples ReplaySamples(const SocialNavDeployment& d, const JointSampler& planner,
                                 bool check = true);

/// Generalized regret of one deployment and the samples it came from.
struct DeploymentScore {
  JointActionSamples samples;      ///< [S, T, 2], replayed
  GeneralizedRegretResult regret;  ///< per step and aggregated
};

/// Replays and scores `d` (file comment). Throws InvalidInput for invalid
/// options and what ReplaySamples throws.
DeploymentScore ScoreDeployment(const SocialNavDeployment& d, const JointSampler& planner,
                                const NavScoreOptions& options);

/// Column names of the per-deployment table (a ScoreTable, driving/io/score_files.h).
/// 0/1 columns are flags; goals are 0 left, 1 straight, 2 right.
namespace nav_columns {
inline constexpr const char* kGrmAvg = "grm_avg";  ///< mean_t GRM_t (AvgReg)
inline constexpr const char* kGrmWst = "grm_wst";  ///< max_t GRM_t (WstReg)
/// mean of GRM_t over the steps in support (empty when none is)
inline constexpr const char* kGrmAvgInSupport = "grm_avg_in_support";
inline constexpr const char* kOutOfSupport =
    "out_of_support";  ///< 1 when any step is out of support
inline constexpr const char* kOutOfSupportSteps = "out_of_support_steps";  ///< how many steps are
/// min_t P(B(â^H_t)), the smallest human box probability
inline constexpr const char* kMinHumanBoxProbability = "min_human_box_probability";
inline constexpr const char* kMinDistance = "min_distance_m";      ///< from the log
inline constexpr const char* kCloseProximity = "close_proximity";  ///< from the log, 0/1
inline constexpr const char* kMispredicted = "mispredicted";       ///< from the log, 0/1
inline constexpr const char* kBehaviorCue = "behaviour_cue";       ///< δ
inline constexpr const char* kRobotGoal = "robot_goal";            ///< g^R
/// ClassifyRobotGoal of the executed plan (g^R or the backup)
inline constexpr const char* kExecutedRobotGoal = "executed_robot_goal";
inline constexpr const char* kPredictedHumanGoal = "predicted_human_goal";
inline constexpr const char* kActualHumanGoal = "actual_human_goal";
/// the fraction of samples whose human went to the actual goal
inline constexpr const char* kActualGoalFraction = "actual_goal_fraction";
}  // namespace nav_columns

/// Column names of the per-step table (a StepTable: scene = the deployment
/// id, replan = 0 (one open-loop plan), step = t in [0, T)).
namespace nav_step_columns {
inline constexpr const char* kGrm = "grm";
inline constexpr const char* kExecLikelihood = "exec_likelihood";
inline constexpr const char* kBestLikelihood = "best_likelihood";
/// the candidate index of the best likelihood, -1 when the executed plan is (one of) the best
inline constexpr const char* kBestCandidate = "best_candidate";
inline constexpr const char* kHumanBoxProbability = "human_box_probability";
inline constexpr const char* kHumanLogDensity = "human_log_density";  ///< nats
inline constexpr const char* kOutOfSupport = "out_of_support";        ///< 0/1
}  // namespace nav_step_columns

/// Scores every deployment on `threads` workers (0 = all cores; each
/// deployment replays from its own seed, so the tables are identical whatever
/// the thread count) into `table` (one row per deployment, in order) and,
/// when non-null, `steps` (T rows per deployment). ScoreParams: metrics =
/// "grm", source = "<source> planner=<planner_spec> <options.Describe()>";
/// beta, min_k and trfd_p keep their defaults (unused here). `progress` (may
/// be null) advances once per deployment. Throws what ScoreDeployment throws
/// (for the first failing deployment).
void ScoreDeployments(std::span<const SocialNavDeployment> deployments, const JointSampler& planner,
                      const std::string& planner_spec, const NavScoreOptions& options, int threads,
                      const std::string& source, ScoreTable* table, StepTable* steps,
                      Progress* progress);

/// Statistics of one group of scored deployments. GRM statistics are over
/// the group's deployments in support (the trusted ones); NaN when none is.
struct GroupSummary {
  std::string group;  ///< "case", "random", "real", "real:<source>", "all"
  int count = 0;
  int out_of_support = 0;                ///< deployments flagged
  double out_of_support_fraction = 0.0;  ///< out_of_support / count (NaN for count 0)
  double mean_grm = 0.0;                 ///< mean grm_avg in support
  double max_grm = 0.0;                  ///< max grm_avg in support
  double mean_grm_all = 0.0;             ///< mean grm_avg over all, flagged included
  int close_proximity = 0;               ///< deployments in close proximity (all)
  int mispredicted = 0;                  ///< mispredicted deployments (all)
  double mean_grm_close = 0.0;           ///< mean grm_avg in support and in close proximity
  double mean_grm_not_close = 0.0;       ///< mean grm_avg in support, not in close proximity
  /// Pearson correlation of grm_avg and close_proximity (0/1, the
  /// point-biserial correlation) over the deployments in support; NaN when
  /// either is constant.
  double grm_close_correlation = 0.0;
};

/// The groups of a scored study, in this order: "case", "random", "real"
/// (each only when present), then "real:<source>" per real source (sorted),
/// then "all". `table` must be ScoreDeployments' table of `deployments`
/// (throws InvalidInput when its scenes are not their ids).
std::vector<GroupSummary> SummarizeScores(std::span<const SocialNavDeployment> deployments,
                                          const ScoreTable& table);

}  // namespace hindsight::socialnav::study
