// The planner side of a social-navigation deployment (docs/method.md §3, the paper's
// hardware study): any generative planner (generative/sampler.h) whose samples
// are the social-navigation world's joint heading actions — the rule-based
// generator ("socialnav-rules"), the VQ-VAE ("vqvae:<checkpoint>"), a user's
// model — draws S joint (robot, human) trajectories in the context (δ, g^R)
// from a logged seed, and the robot executes one of them open loop.
//
// The executed plan is the planner's most likely robot plan: the sample s
// whose robot trajectory maximises
//     L_s = Σ_t log p^R_t(a^R_{s,t})
// where p^R_t is the robot-marginal KDE of step t (generative/kde.h: Gaussian
// product kernel, Scott's bandwidths over the robot dimensions only, headings
// wrapped) built from the robot part of all S samples, each sample's own
// action included; ties go to the lower index. For a multimodal planner this
// picks a sample from the heaviest, tightest mode (the robot's goal the
// planner believes in), and the executed plan is a plan the planner really
// proposed (not an average of two modes, which could be no plan at all).
//
// What the planner predicted of the human: the fraction of samples whose human
// part goes to each human goal (SocialNavWorld::ClassifyHumanGoal of the
// sample's human headings) and the most frequent goal (ties to the lower goal:
// left, straight, right).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "generative/kde.h"
#include "generative/sampler.h"
#include "socialnav/world/rule_based.h"
#include "socialnav/world/world.h"

namespace hindsight::socialnav::study {

/// The paper's number of planner samples per deployment (S = 250).
inline constexpr int kPaperNumSamples = 250;

/// The robot dimension every social-navigation planner samples: the robot's
/// heading at the end of each step, rad (an angle).
inline constexpr const char* kRobotHeadingDim = "robot_heading_rad";
/// The human dimension: the pedestrian's heading at the end of each step, rad.
inline constexpr const char* kHumanHeadingDim = "human_heading_rad";

/// The world every deployment of the study runs in: the default
/// SocialNavWorld (world.h). `hindsight.socialnav/1` logs record it and accept
/// only it.
const socialnav::SocialNavWorld& StudyWorld();

/// Empty when `sampler` fits `world`: horizon() = world.num_steps(), exactly
/// one robot dimension kRobotHeadingDim and one human dimension
/// kHumanHeadingDim, both angles. Otherwise what does not fit, e.g.
/// "horizon = 8, robot dims [turn_rate_radps], human dims []: expected horizon
/// = 6, robot dims [robot_heading_rad (angle)], human dims [human_heading_rad
/// (angle)]".
std::string CheckPlannerFitsWorld(const JointSampler& sampler,
                                  const socialnav::SocialNavWorld& world);

/// The sampler `spec` names (generative/sampler_registry.h MakeSampler),
/// checked with CheckPlannerFitsWorld against StudyWorld(). Throws what
/// MakeSampler throws (an unknown spec, a missing or broken checkpoint), and
/// InvalidInput "planner \"<spec>\" (<name>) does not fit the social-navigation
/// world: <why>" for a sampler of other dimensions (e.g. "perception-rules").
std::shared_ptr<const JointSampler> MakeSocialNavPlanner(const std::string& spec);

/// S = num_samples joint samples of `sampler` in `context`, drawn from
/// Rng(sample_seed): the same seed gives the same samples, bit for bit.
/// Throws what JointSampler::Sample throws.
JointActionSamples DrawPlannerSamples(const JointSampler& sampler,
                                      const socialnav::SocialNavContext& context, int num_samples,
                                      std::uint64_t sample_seed);

/// The robot part of `samples` as a batch of its own: [S, T, D_R], the robot
/// dims, no human dims. Throws InvalidInput when `samples` is invalid.
JointActionSamples RobotOnlySamples(const JointActionSamples& samples);

/// L_s of the file comment for every sample, [S], nats: the sum over steps of
/// the robot-marginal KDE log-density (options `kde`; Scott by default) at the
/// sample's own robot action. Throws InvalidInput when `samples` is invalid or
/// `kde` fails (a fixed bandwidth list must have D_R values).
std::vector<double> RobotPlanLogLikelihoods(const JointActionSamples& samples,
                                            const KdeOptions& kde = {});

/// argmax_s L_s, ties to the lower index: the executed plan's sample.
int MostLikelyRobotPlan(const JointActionSamples& samples, const KdeOptions& kde = {});

/// What the planner's samples say the human will do.
struct HumanGoalPrediction {
  /// Fraction of the samples whose human part goes to each goal (indexed by
  /// HumanGoal); each in [0, 1], they sum to 1.
  socialnav::HumanGoalProbabilities fractions{};
  /// The most frequent goal (ties to the lower goal).
  socialnav::HumanGoal goal = socialnav::HumanGoal::kStraight;
};

/// The human-goal fractions of `samples` in `world` (file comment). `samples`
/// must fit the world (CheckPlannerFitsWorld's dims; throws InvalidInput
/// otherwise).
HumanGoalPrediction PredictHumanGoal(const JointActionSamples& samples,
                                     const socialnav::SocialNavWorld& world);

/// The most frequent goal of `fractions` (ties to the lower goal).
socialnav::HumanGoal MostFrequentGoal(const socialnav::HumanGoalProbabilities& fractions);

/// A fingerprint of the samples: "fnv1a64:<16 hex digits>", FNV-1a over S, T,
/// D and the IEEE-754 bytes of every value (little-endian, [S, T, D] order).
/// Scoring redraws the samples from the logged seed and compares this, so a
/// log scored with another planner (or a planner that does not replay) is
/// caught.
std::string SamplesDigest(const JointActionSamples& samples);

/// One decision of the planner in a context.
struct PlannerDecision {
  JointActionSamples samples;              ///< [S, T, 2], drawn from the sample seed
  int executed_sample = 0;                 ///< MostLikelyRobotPlan(samples)
  std::vector<double> robot_headings_rad;  ///< [T]: the executed sample's robot part
  HumanGoalPrediction prediction;          ///< PredictHumanGoal(samples, world)
  std::string digest;                      ///< SamplesDigest(samples)
};

/// Draws the samples (DrawPlannerSamples) and decides (the file comment).
PlannerDecision Decide(const JointSampler& sampler, const socialnav::SocialNavWorld& world,
                       const socialnav::SocialNavContext& context, int num_samples,
                       std::uint64_t sample_seed);

}  // namespace hindsight::socialnav::study
