// The rule-based generator of the social-navigation training data (docs/method.md §3,
// "The training data (the rule-based generator)"): the pedestrian's goal from the noisy
// behavior cue δ + ε; the robot's goal g^R or, when g^R conflicts with the pedestrian's,
// the backup goal with probability 0.8; both then follow their noisy proportional
// controllers. Six joint outcomes.
//
// Draw order (what replays): Sample draws ε, then one Bernoulli only on a conflict,
// then T pedestrian and T robot normals, all from the caller's Rng; Generate's
// trajectory i draws from Rng(DeriveSeed(seed, i)): g^R, then δ, then as Sample.
// Reference (the draw order in full, the choices of δ, ε and g^R, the expected outcome
// frequencies): docs/socialnav.md, "The rule-based generator".
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"
#include "generative/sampler.h"
#include "socialnav/world/world.h"

namespace hindsight::socialnav {

/// The training-set size of docs/method.md §3.
inline constexpr int kPaperDatasetSize = 10000;

/// The rule-based generator's distributions (the world holds the geometry and
/// the controllers).
struct RuleBasedOptions {
  /// Standard deviation of ε added to the cue before thresholding; finite, >= 0.
  double cue_noise_stddev = 0.1;
  /// δ + ε below this: the pedestrian goes left; in [0, right_threshold).
  double left_threshold = 1.0 / 3.0;
  /// δ + ε above this: the pedestrian goes right; in (left_threshold, 1].
  double right_threshold = 2.0 / 3.0;
  /// Probability that the robot takes the backup goal when its goal conflicts
  /// with the pedestrian's; in [0, 1].
  double switch_probability = 0.8;
  /// Probability that a data-set trajectory has g^R = goal 0; in [0, 1].
  double goal0_probability = 0.5;

  /// Empty when valid, else the first broken rule naming the field and value,
  /// e.g. "switch_probability = 1.5: must be in [0, 1]".
  std::string Validate() const;
};

/// The conditioning of one trajectory.
struct SocialNavContext {
  double behaviour_cue = 0.5;  ///< δ ∈ [0, 1]
  int robot_goal = 0;          ///< g^R ∈ {0, 1}
};

/// One joint trajectory of the generator and its latent choices.
struct SocialNavDemo {
  double behaviour_cue = 0.0;  ///< δ (context)
  int primary_goal = 0;        ///< g^R (context)
  double cue_noise = 0.0;      ///< ε drawn
  HumanGoal human_goal = HumanGoal::kStraight;
  bool conflict = false;                   ///< world.Conflicts(human_goal, primary_goal)
  int robot_goal = 0;                      ///< the goal the robot headed for (g^R or the backup)
  std::vector<double> robot_headings_rad;  ///< T robot heading actions
  std::vector<double> human_headings_rad;  ///< T pedestrian heading actions

  /// OutcomeId(human_goal, robot_goal).
  int outcome() const { return OutcomeId(human_goal, robot_goal); }
};

/// Probabilities of the three human goals, indexed by HumanGoal.
using HumanGoalProbabilities = std::array<double, kNumHumanGoals>;
/// Probabilities of the six joint outcomes, indexed by OutcomeId.
using OutcomeProbabilities = std::array<double, kNumOutcomes>;

/// The rule-based generator. Immutable; Sample and Generate are const and
/// thread-safe (each caller brings its own Rng).
class RuleBasedGenerator {
 public:
  /// Throws InvalidInput when `options` fails Validate (message prefixed by
  /// "RuleBasedOptions.").
  explicit RuleBasedGenerator(SocialNavWorld world = SocialNavWorld(),
                              const RuleBasedOptions& options = {});

  const SocialNavWorld& world() const { return world_; }
  const RuleBasedOptions& options() const { return options_; }

  /// One joint trajectory given `context`, drawn from `rng` in the order of
  /// the file comment. Throws InvalidInput unless behaviour_cue is finite in
  /// [0, 1] and robot_goal is 0 or 1.
  SocialNavDemo Sample(const SocialNavContext& context, Rng& rng) const;

  /// The training set: `count` trajectories, trajectory i from
  /// Rng(DeriveSeed(seed, i)) (file comment). Throws InvalidInput for count < 0.
  std::vector<SocialNavDemo> Generate(int count = kPaperDatasetSize, std::uint64_t seed = 0) const;

  /// P(h | δ): P(left) = Φ((left_threshold − δ)/σ), P(right) =
  /// 1 − Φ((right_threshold − δ)/σ), straight the rest (σ = cue_noise_stddev;
  /// for σ = 0 the thresholds decide exactly as in Sample). Throws like Sample.
  HumanGoalProbabilities HumanGoalProbabilitiesGiven(double behaviour_cue) const;
  /// P(outcome | δ, g^R) exactly: P(h | δ) · P(robot goal | h, g^R), where the
  /// robot keeps g^R with probability 1 without a conflict and with
  /// 1 − switch_probability with one. Throws like Sample.
  OutcomeProbabilities OutcomeProbabilitiesGiven(const SocialNavContext& context) const;
  /// P(h) of a data-set trajectory, δ ~ U[0, 1]: in closed form,
  /// ∫0^1 Φ((c − δ)/σ) dδ = G(c) − G(c − 1) with G(x) = x Φ(x/σ) + σ φ(x/σ)
  /// (G(x) = max(x, 0) for σ = 0).
  HumanGoalProbabilities ExpectedHumanGoalFrequencies() const;
  /// The expected outcome frequencies of Generate (δ ~ U[0, 1], g^R = 0 with
  /// goal0_probability), in closed form from the above.
  OutcomeProbabilities ExpectedOutcomeFrequencies() const;

 private:
  void CheckContext(const char* what, const SocialNavContext& context) const;
  // P(robot goal | h, g^R), indexed by robot goal.
  std::array<double, kNumRobotGoals> RobotGoalProbabilities(HumanGoal h, int primary_goal) const;

  SocialNavWorld world_;
  RuleBasedOptions options_;
};

/// The rule-based generator as a generative planner's sampler (generative/
/// sampler.h): "the planner = the data-generating process", the baseline for
/// generalized regret before any learned model exists.
///
/// Context: "behaviour_cue" (δ, in [0, 1]) and "robot_goal" (g^R, 0 or 1).
/// Samples: T = world.num_steps(), robot dim "robot_heading_rad" and human dim
/// "human_heading_rad", both angles (heading at the end of each step, rad).
/// Sample s is RuleBasedGenerator::Sample(context, rng), s = 0..S−1 in order.
class SocialNavRuleSampler : public JointSampler {
 public:
  explicit SocialNavRuleSampler(RuleBasedGenerator generator = RuleBasedGenerator());

  const RuleBasedGenerator& generator() const { return generator_; }

  std::string name() const override { return "socialnav_rules"; }
  int horizon() const override { return generator_.world().num_steps(); }
  std::vector<ActionDim> robot_dims() const override;
  std::vector<ActionDim> human_dims() const override;

  /// The SocialNavContext of a sampler context: throws InvalidInput for a
  /// missing name, a behaviour_cue outside [0, 1] or a robot_goal other than
  /// exactly 0 or 1.
  static SocialNavContext ContextFrom(const SamplerContext& context);
  /// The sampler context of `context`: {"behaviour_cue", δ}, {"robot_goal", g}.
  static SamplerContext ToSamplerContext(const SocialNavContext& context);

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                              Rng& rng) const override;

 private:
  RuleBasedGenerator generator_;
};

/// The demos as a [S, T, 2] batch (robot heading, human heading), S =
/// demos.size() (>= 1), with SocialNavRuleSampler's dims; all demos must have
/// T = world.num_steps() actions per agent. Throws InvalidInput otherwise.
JointActionSamples ToJointSamples(const std::vector<SocialNavDemo>& demos,
                                  const SocialNavWorld& world);

}  // namespace hindsight::socialnav
