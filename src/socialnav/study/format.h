// The social-navigation study's deployment log, `hindsight.socialnav/1`: one
// JSON document per deployment of a generative planner (docs/socialnav.md
// documents every field; this header is the in-memory form).
//
// A deployment is one open-loop interaction of 6 steps of 0.5 s, as on the
// paper's hardware, where the robot executes one 6-step plan: the context
// (behavior cue δ, robot goal g^R), the planner's S samples — not stored:
// they are redrawn from the logged seed, bit for bit, and checked against
// the logged digest — the executed robot plan (the planner's most likely
// sample, socialnav/study/planner.h), what the planner predicted of the human, the
// observed human trajectory, and what came of it (the minimum robot–human
// distance, close proximity, misprediction). Kinds: "case" (the paper's three
// qualitative cases), "random" (a random batch) and "real" (a recorded
// pedestrian placed into the scene, with its provenance).
//
// Units: metres, radians (world frame of socialnav/world/world.h, counter-clockwise
// from +x), seconds. Headings are the agents' heading actions (the heading at
// the end of each step, kinematics.h); positions are at the step times
// t = 0..T. Derived fields (the actual human goal, the minimum distance, close
// proximity, misprediction) are stored for readers and checked against the
// rest on reading. Version 1 logs the default social-navigation world (its
// geometry and speeds are written in each document) and accepts only it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "socialnav/study/planner.h"
#include "socialnav/world/world.h"

namespace hindsight::socialnav::study {

/// The format name of a deployment document.
inline constexpr const char* kSocialNavFormat = "hindsight.socialnav/1";
/// The only rule version 1 knows for choosing the executed plan
/// (MostLikelyRobotPlan).
inline constexpr const char* kMostLikelySampleRule = "most-likely-sample";

/// What kind of deployment a log is.
enum class DeploymentKind {
  kCase,    ///< one of the paper's qualitative cases (deployments.h QualitativeCases)
  kRandom,  ///< a random deployment: δ ~ U[0, 1], the human from the rule-based generator
  kReal,    ///< a real recorded pedestrian through the hardware log path
};

/// "case", "random", "real".
std::string_view ToString(DeploymentKind kind);
/// Parses "case" / "random" / "real"; throws InvalidInput naming the value.
DeploymentKind ParseDeploymentKind(std::string_view name);
/// Parses "left" / "straight" / "right"; throws InvalidInput naming the value.
socialnav::HumanGoal ParseHumanGoal(std::string_view name);

/// Where a real deployment's pedestrian comes from (kind kReal only).
struct TrackProvenance {
  std::string file;           ///< the track file as it was read (a path)
  std::string relative_path;  ///< relative to the folder searched ('/'-separated), or the file name
  std::string
      source;  ///< the group results are reported by: "citr/vci_front", "eth_ucy/biwi_hotel"
  std::string recording;  ///< tracks::ToString(TrackSource): "citr_pedestrian", "eth_ucy", "user"
  std::string track_id;   ///< the agent's id in its file
  double recording_rate_hz = 0.0;  ///< the file's frame rate, Hz (> 0): 29.97 CITR, 2.5 ETH/UCY
  /// How the recording reached the 12 Hz lidar rate: "none" (nearest frames,
  /// a faster recording) or "linear" (interpolated, a slower one).
  std::string interpolation = "none";
  double noise_stddev_m = 0.0;   ///< lidar noise added at 12 Hz, m (>= 0; 0 = none)
  std::uint64_t noise_seed = 0;  ///< its seed
  int start_index = 0;        ///< the episode's start in the 2 Hz smoothed path (tracks::Episode)
  double start_time_s = 0.0;  ///< recording time of the start, s
  /// The history chord's direction in the recording's frame, rad (what the
  /// scene's "straight" is aligned to).
  double initial_direction_rad = 0.0;
  bool interpolated = false;  ///< a position of the episode or its history was interpolated
  /// [T]: the heading of step t was carried over a stationary step (the person
  /// moved less than stationary_step_m in it).
  std::vector<bool> stationary;
  /// Number of true entries of `stationary`.
  int num_stationary() const;
};

/// One deployment (the in-memory form of a `hindsight.socialnav/1` document).
struct SocialNavDeployment {
  /// Unique id within a store: "case-nominal", "random-0007",
  /// "real/citr/vci_front/<file stem>/<track>/<start>"; non-empty, printable,
  /// no ',' (it is a --scene list item).
  std::string id;
  DeploymentKind kind = DeploymentKind::kCase;
  /// kCase: the case's name ("nominal", "harmless-misprediction",
  /// "close-proximity" or a user's); empty for the other kinds.
  std::string case_name;
  /// The deployment's seed (deployments.h): the human's draw and the sample seed come from it.
  std::uint64_t seed = 0;
  /// The planner's conditioning: δ ∈ [0, 1] and g^R ∈ {0, 1}.
  socialnav::SocialNavContext context;

  /// The planner spec that simulated it ("socialnav-rules", "vqvae:model.pt").
  std::string planner_spec;
  /// The planner's JointSampler::name() ("socialnav_rules", "vqvae").
  std::string planner_name;
  /// S, the number of samples drawn (>= 1; the paper: 250).
  int num_samples = kPaperNumSamples;
  /// The samples are sampler.Sample(context, S, Rng(sample_seed)).
  std::uint64_t sample_seed = 0;
  /// SamplesDigest of those samples.
  std::string samples_digest;
  /// The executed plan's sample, in [0, S) (the rule kMostLikelySampleRule).
  int executed_sample = 0;
  /// What the samples predicted of the human.
  HumanGoalPrediction prediction;

  /// [T] the executed robot plan (the executed sample's robot headings), rad.
  std::vector<double> robot_headings_rad;
  /// [T] the observed human heading actions â^H, rad.
  std::vector<double> human_headings_rad;
  /// [T + 1] the observed human positions, m; the first is the world's human
  /// start. For kCase / kRandom they are the constant-speed walker's positions
  /// of the headings; for kReal the placed real positions.
  std::vector<Point2> human_positions_m;
  /// The goal the simulated human's controller steered to (kCase, kRandom);
  /// absent for kReal (nobody knows where a real person meant to go).
  std::optional<socialnav::HumanGoal> intended_human_goal;
  /// kRandom: the cue noise ε the generator drew (the human went left when
  /// δ + ε < 1/3, right when > 2/3); absent otherwise.
  std::optional<double> cue_noise;

  /// World::ClassifyHumanGoal(human_headings_rad): where the human went.
  socialnav::HumanGoal actual_human_goal = socialnav::HumanGoal::kStraight;
  /// Minimum robot–human distance over the episode, m (kinematics.h
  /// MinDistance between the executed plan's positions and
  /// human_positions_m, linear motion between step times).
  double min_distance_m = 0.0;
  /// min_distance_m < world.proximity_radius_m.
  bool close_proximity = false;
  /// actual_human_goal != prediction.goal.
  bool mispredicted = false;

  /// kReal only: where the pedestrian comes from.
  std::optional<TrackProvenance> track;
};

/// Fills the derived fields (actual_human_goal, min_distance_m,
/// close_proximity, mispredicted) from the headings, positions and
/// prediction of `d` in `world`. Preconditions: the headings have T values and
/// the positions T + 1 (throws InvalidInput otherwise).
void ComputeOutcome(const socialnav::SocialNavWorld& world, SocialNavDeployment* d);

/// Empty when `d` obeys every rule of docs/socialnav.md in StudyWorld(), else
/// the first broken one naming the field, its value and the rule, e.g.
/// "context.behaviour_cue = 1.5: must be in [0, 1]" or "outcome.min_distance_m
/// = 2: expected 0.7512 (recomputed from the headings and positions)".
std::string ValidateDeployment(const SocialNavDeployment& d);

/// The document of `d` (keys in the documented order, doubles in their
/// shortest round-trip form): one line when indent < 0, else pretty-printed
/// with `indent` spaces. Throws InvalidInput when `d` fails ValidateDeployment.
std::string DeploymentToJson(const SocialNavDeployment& d, int indent = -1);

/// Parses and validates one document; `source` names the text in errors:
/// "<source>: deployment \"<id>\": <field> = <value>: <rule>" (without the id
/// part when the id itself cannot be read). Keys not in the format are
/// ignored. Throws InvalidInput.
SocialNavDeployment ParseDeploymentJson(std::string_view text, const std::string& source);

}  // namespace hindsight::socialnav::study
