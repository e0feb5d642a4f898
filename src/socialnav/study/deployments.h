// Making social-navigation deployments (`hindsight socialnav simulate`): the
// paper's three qualitative cases, a batch of random deployments, and real
// recorded pedestrians through the hardware log path; then the planner acts
// in each (socialnav/study/planner.h) and the result is a `hindsight.socialnav/1`
// log (format.h).
//
// A deployment is one open-loop interaction, as on the paper's hardware: the
// robot executes one 6-step plan of 0.5 s steps while the human walks. First
// a setup fixes everything but the planner (the context and the observed
// human), then Deploy lets the planner draw its S samples and execute its
// most likely robot plan.
//
// Seeds. Every deployment has its own seed
//     seed_d = DeriveSeed(DeriveSeed(study_seed, stream(kind)), index)
// with stream 1 for cases, 2 for random deployments, 3 for real ones, and
// index = the case's position in QualitativeCases(), the random deployment's
// number i, or (real) the FNV-1a 64 hash of the deployment's id (so adding a
// track file never changes another file's seeds). From it:
//     sample seed = DeriveSeed(seed_d, 0)   the planner's samples (logged)
//     human seed  = DeriveSeed(seed_d, 1)   the simulated human's draws
//     goal seed   = DeriveSeed(seed_d, 2)   g^R of a real deployment under kUniform
// and a real track's lidar noise uses DeriveSeed(DeriveSeed(study_seed, 3),
// hash of "<relative path>#<track id>"). Everything replays bit for bit from
// the study seed, on any thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/progress.h"
#include "generative/sampler.h"
#include "socialnav/study/format.h"
#include "tracks/episode.h"
#include "tracks/hardware_path.h"
#include "tracks/summary.h"

namespace hindsight::socialnav::study {

/// One of the paper's qualitative cases: the context and the goal the human
/// really walks to (with the world's noisy controller, seeded).
struct QualitativeCase {
  const char* name;                 ///< the case's name, also its id "case-<name>"
  double behaviour_cue;             ///< δ
  int robot_goal;                   ///< g^R
  socialnav::HumanGoal human_goal;  ///< where the human walks
  const char* description;          ///< one line, for docs and the summary
};

/// The three cases, in this order (checked against the world's conflict table
/// by the tests):
///  - "nominal": δ = 0.5, g^R = 0, the human walks straight — the planner
///    predicts straight, correctly; goal 0 is clear of a straight human.
///  - "harmless-misprediction": δ = 0.15, g^R = 0, the human walks straight —
///    the planner predicts left, wrongly, but goal 0 is clear of both a left
///    and a straight human, so the error does not matter.
///  - "close-proximity": δ = 0.5, g^R = 0, the human turns right — the planner
///    predicts straight, the robot keeps goal 0, and a right-turning human
///    walks into its path (the conflict right / goal 0).
std::span<const QualitativeCase> QualitativeCases();

/// How g^R is chosen for random and real deployments.
enum class RobotGoalRule {
  kGoal0,      ///< always goal 0
  kGoal1,      ///< always goal 1
  kAlternate,  ///< deployment k gets goal k mod 2 (k counts the batch's deployments in order)
  kUniform,    ///< goal 0 or 1 with probability 1/2 each, from the deployment's seed
};

/// "0", "1", "alternate", "uniform".
std::string_view ToString(RobotGoalRule rule);
/// Parses the names above; throws InvalidInput naming the value otherwise.
RobotGoalRule ParseRobotGoalRule(std::string_view name);

/// seed_d of the file comment.
std::uint64_t DeploymentSeed(std::uint64_t study_seed, DeploymentKind kind, std::uint64_t index);
/// The planner's sample seed of a deployment: DeriveSeed(seed_d, 0).
std::uint64_t SampleSeedOf(std::uint64_t deployment_seed);

/// A deployment before the planner acts: a SocialNavDeployment of which only
/// the fields that do not depend on the planner are set (id, kind, case_name,
/// seed, context, the observed human's headings and positions,
/// intended_human_goal, cue_noise, track); Deploy fills the rest.
using DeploymentSetup = SocialNavDeployment;

/// The three cases of QualitativeCases() (ids "case-<name>"): the human's T
/// headings are the world's noisy controller (RolloutHeadings with the human
/// controller) towards the case's goal, drawn from Rng(human seed).
std::vector<DeploymentSetup> CaseSetups(std::uint64_t study_seed);

/// `count` random deployments "random-0000", "random-0001", ... (four digits
/// at least). Deployment i draws from Rng(human seed): first u ~ U[0, 1)
/// (g^R = 0 when u < 1/2 under kUniform; drawn whatever the rule, so the
/// rest does not depend on it), then δ ~ U[0, 1), then the rule-based
/// generator's joint trajectory RuleBasedGenerator::Sample((δ, g^R), rng) of
/// which the human part is the observed human (its cue noise ε makes some
/// humans go where δ does not say). Throws InvalidInput for count < 0.
std::vector<DeploymentSetup> RandomSetups(int count, std::uint64_t study_seed,
                                          RobotGoalRule rule = RobotGoalRule::kUniform);

/// The track files `inputs` name: a folder is searched (tracks::FindTrackFiles;
/// its vehicle files are left out: they are not pedestrians; a folder named
/// `citr` or `eth_ucy`, the data layout's dataset folders, is searched from
/// its parent and keeps its own files, so that they are named as when the
/// whole data folder is given), a folder without track files is an
/// InvalidInput; a file is taken
/// by its name (`*_traj_ped_filtered.csv`: CITR pedestrians; `*.txt`:
/// ETH/UCY; relative path = the file name, source = "<parent folder>/<stem>"
/// for ETH/UCY and the parent folder's name for CITR). Order: the inputs', a
/// folder's files by relative path. Throws IoError for a missing input,
/// InvalidInput for a file of another kind (naming it and the rule).
std::vector<tracks::TrackFile> ResolveTrackInputs(const std::vector<std::filesystem::path>& inputs);

/// Options of real-track deployments.
struct RealTrackOptions {
  /// The hardware log path (12 Hz → SMA → 2 Hz headings). Its `upsampling`
  /// must be kLinear for ETH/UCY (2.5 Hz) files: the default kNone refuses
  /// them (RealSetups reports them in `refused`). noise_seed is ignored: each
  /// track's noise seed comes from the study seed (file comment).
  tracks::HardwarePathOptions path;
  /// How paths are cut into episodes; num_actions must be the world's T (6).
  tracks::EpisodeOptions episode;
  /// g^R of the episodes (the k-th episode in file / track / start order).
  RobotGoalRule robot_goal = RobotGoalRule::kAlternate;

  /// Empty when valid, else "path.sma_window = 4: ..." or
  /// "episode.num_actions = 8: must be the world's num_steps = 6".
  std::string Validate() const;
};

/// What one track file gave.
struct RealFileSummary {
  std::string relative_path;
  std::string source;
  int tracks = 0;                  ///< tracks (agents) in the file
  double recording_rate_hz = 0.0;  ///< the file's frame rate, Hz (0 when it has no tracks)
  int usable_tracks = 0;           ///< tracks with at least one episode
  int episodes = 0;
  /// Why the file was not used (a 2.5 Hz file without upsampling); empty
  /// when it was.
  std::string refused;
};

/// The setups of real deployments and what each file gave.
struct RealSetups {
  std::vector<DeploymentSetup> setups;
  std::vector<RealFileSummary> files;  ///< one per input file, in input order
  /// Number of files with a non-empty `refused`.
  int num_refused() const;
};

/// Every episode of every pedestrian track of `files`: the track through
/// tracks::RunHardwarePath(options.path, its own noise seed), cut by
/// tracks::SplitEpisodes(options.episode, socialnav::SceneAnchorOf(world)),
/// δ = world.BehaviorCue(episode headings) as on the hardware, g^R by
/// options.robot_goal, the observed human = the episode's headings and its
/// placed real positions. Ids "real/<relative path without extension>/<track
/// id>/<start index>" (',' replaced by '_'). A file slower than the lidar rate
/// without upsampling is skipped and reported (`refused`), not thrown. Throws
/// InvalidInput for invalid options and what the loaders throw for a
/// malformed file (path and line), IoError for an unreadable one.
RealSetups MakeRealSetups(const std::vector<tracks::TrackFile>& files,
                          const RealTrackOptions& options, std::uint64_t study_seed);

/// The planner acts in `setup`: draws num_samples samples from the sample
/// seed (SampleSeedOf(setup.seed)), executes its most likely robot plan and
/// records its prediction; the outcome fields are computed (ComputeOutcome).
/// `planner_spec` is recorded.
/// Throws what the planner throws, InvalidInput when it does not fit the
/// world or the result breaks a rule of the format.
SocialNavDeployment Deploy(const JointSampler& planner, const std::string& planner_spec,
                           const DeploymentSetup& setup, int num_samples);

/// Whether `stored` is what Deploy(planner, spec, setup, num_samples) made of
/// `setup` as far as the setup decides: the same id, kind, case, seed,
/// context, observed human (headings, positions, intended goal, cue noise,
/// track), number of samples and sample seed, and the outcome fields that
/// follow from them and its executed plan (the planner is the store's, one per
/// store). `socialnav simulate` skips such a deployment when it resumes.
bool IsDeploymentOfSetup(const SocialNavDeployment& stored, const DeploymentSetup& setup,
                         int num_samples);

/// Deploy over every setup on `threads` workers (0 = all cores; results in
/// setup order, identical whatever the thread count); `progress` (may be
/// null) advances once per deployment.
std::vector<SocialNavDeployment> DeployAll(const JointSampler& planner,
                                           const std::string& planner_spec,
                                           std::span<const DeploymentSetup> setups, int num_samples,
                                           int threads, Progress* progress);

/// How many deployments of one group were mispredicted or came close.
struct DeploymentCounts {
  std::string group;  ///< "case", "random" or "real:<source>"
  int deployments = 0;
  int mispredicted = 0;
  int close_proximity = 0;
};

/// `deployments` counted by group (a real track's group is "real:" and its
/// source; the others' their kind), groups in name order.
std::vector<DeploymentCounts> CountByGroup(std::span<const SocialNavDeployment> deployments);

}  // namespace hindsight::socialnav::study
