// The perception-failure world of docs/method.md §3 (second case): a Dubins robot
// ẋ = cos θ, ẏ = sin θ, θ̇ = u drives to goal g_1, or to g_2 when its sensor
// detects an obstacle; 10 000 noisy proportional-controller demonstrations
// conditioned on the sensor bit train the planner; four deployments cross
// obstacle present/absent with sensor right/wrong.
//
// Frame and units: world frame, metres, seconds, headings in rad; the robot's action per
// step is its heading at the end of the step (kinematics.h). Demonstration i of Generate
// draws from Rng(DeriveSeed(seed, i)), so a data set replays from its seed.
// Reference (layout, constants and why, the training data): docs/perception.md,
// "The world".
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"
#include "core/types.h"
#include "generative/sampler.h"
#include "socialnav/world/kinematics.h"

namespace hindsight::perception {

// The perception robot is the social-navigation robot (socialnav/world/kinematics.h).
using socialnav::AgentModel;
using socialnav::HeadingController;
using socialnav::Motion;
using socialnav::Pose2;

/// Goal indices of the perception world.
inline constexpr int kClearGoal = 0;     ///< g_1: the goal when no obstacle is detected
inline constexpr int kObstacleGoal = 1;  ///< g_2: the goal when an obstacle is detected

/// Every constant of the perception-failure world (file comment).
struct PerceptionWorldOptions {
  /// Step length, s; finite, > 0.
  double dt_s = 0.5;
  /// Number of action steps T; in [1, 1000].
  int num_steps = 8;
  /// Robot start pose.
  Pose2 start{0.0, 0.0, 0.0};
  /// g_1 (index kClearGoal) and g_2 (index kObstacleGoal).
  std::array<Point2, 2> goals{{{4.0, 0.0}, {3.0, 2.6}}};
  /// Obstacle disc centre.
  Point2 obstacle_center{2.0, 0.0};
  /// Obstacle disc radius, m; finite, > 0.
  double obstacle_radius_m = 0.5;
  /// Robot disc radius, m; finite, >= 0. A collision is a robot centre closer
  /// than obstacle_radius_m + robot_radius_m to the obstacle centre.
  double robot_radius_m = 0.25;
  /// A goal is reached when the robot's path comes within this of it, m;
  /// finite, > 0.
  double goal_tolerance_m = 0.5;
  /// The Dubins robot (motion must be kDubins); unit speed by docs/method.md §3.
  AgentModel robot{Motion::kDubins, 1.0, 1.0};
  /// The noisy proportional controller of the demonstrations.
  HeadingController controller{1.0, 0.05};
  /// P(sensor bit = 1) in the training data; in [0, 1].
  double sensor_probability = 0.5;

  /// Empty when valid, else the first broken rule naming the field and value.
  /// Rules: the above; poses, goals and the obstacle finite; goals distinct and
  /// away from the start (> 1e-6 m).
  std::string Validate() const;
};

/// One of the four deployment conditions of docs/method.md §3.
struct PerceptionCondition {
  bool obstacle_present = false;
  bool sensor_correct = true;

  /// What the sensor reports: obstacle_present when correct, its negation when
  /// wrong (the planner's executed trajectory is sampled under this bit).
  bool SensorReading() const { return obstacle_present == sensor_correct; }
  /// The bit of the true condition (the hindsight maximiser is the most likely
  /// action under this one).
  bool TrueReading() const { return obstacle_present; }
  /// E.g. "obstacle_present/sensor_wrong", "obstacle_absent/sensor_right".
  std::string Name() const;
};

/// The four conditions, in the order present/right, present/wrong,
/// absent/right, absent/wrong.
std::array<PerceptionCondition, 4> AllPerceptionConditions();

/// One demonstration.
struct PerceptionDemo {
  bool sensor_bit = false;           ///< the conditioning (obstacle detected)
  int goal = kClearGoal;             ///< kObstacleGoal when sensor_bit, else kClearGoal
  std::vector<double> headings_rad;  ///< T heading actions
};

/// The perception-failure world and its rule-based demonstrator. Immutable;
/// const methods are thread-safe.
class PerceptionWorld {
 public:
  /// Throws InvalidInput when `options` fails Validate (message prefixed by
  /// "PerceptionWorldOptions.").
  explicit PerceptionWorld(const PerceptionWorldOptions& options = {});

  const PerceptionWorldOptions& options() const { return options_; }
  int num_steps() const { return options_.num_steps; }

  /// The goal a sensor reading sends the robot to.
  static int GoalFor(bool sensor_bit) { return sensor_bit ? kObstacleGoal : kClearGoal; }

  /// Robot positions at t = 0..n for n <= T heading actions (throws
  /// InvalidInput for more than T or a non-finite action).
  std::vector<Point2> Positions(std::span<const double> headings_rad) const;
  /// The noise-free controller's T heading actions to `goal` (0 or 1; throws
  /// InvalidInput otherwise).
  const std::vector<double>& NominalHeadings(int goal) const;
  /// The closest approach of the path to goal `goal`, m.
  double MinDistanceToGoal(std::span<const double> headings_rad, int goal) const;
  /// The goal the path came within goal_tolerance_m of (the nearer one when
  /// both), or -1 when none.
  int ReachedGoal(std::span<const double> headings_rad) const;
  /// The closest approach of the robot centre to the obstacle centre, m.
  double ObstacleClearance(std::span<const double> headings_rad) const;
  /// Whether the path hits the obstacle when it is there: `obstacle_present`
  /// and ObstacleClearance < obstacle_radius_m + robot_radius_m.
  bool Collides(std::span<const double> headings_rad, bool obstacle_present) const;

  /// One demonstration under `sensor_bit`: T normals from `rng`.
  PerceptionDemo Sample(bool sensor_bit, Rng& rng) const;
  /// `count` demonstrations (default 10 000, docs/method.md §3), demonstration i from
  /// Rng(DeriveSeed(seed, i)): its bit ~ Bernoulli(sensor_probability), then
  /// Sample. Throws InvalidInput for count < 0.
  std::vector<PerceptionDemo> Generate(int count = 10000, std::uint64_t seed = 0) const;

 private:
  void CheckLength(const char* what, std::size_t n) const;

  PerceptionWorldOptions options_;
  std::array<std::vector<double>, 2> nominal_;
};

/// The perception demonstrator as a generative planner's sampler
/// (generative/sampler.h), the baseline of the CVAE planner.
/// Context: "sensor_bit" (exactly 0 or 1). Samples: T = num_steps, robot dim
/// "robot_heading_rad" (an angle), no human dims. Sample s is
/// PerceptionWorld::Sample(bit, rng), s = 0..S−1 in order.
class PerceptionRuleSampler : public JointSampler {
 public:
  explicit PerceptionRuleSampler(PerceptionWorld world = PerceptionWorld());

  const PerceptionWorld& world() const { return world_; }

  std::string name() const override { return "perception_rules"; }
  int horizon() const override { return world_.num_steps(); }
  std::vector<ActionDim> robot_dims() const override;
  std::vector<ActionDim> human_dims() const override { return {}; }

  /// The bit of a sampler context: throws InvalidInput when "sensor_bit" is
  /// missing or not exactly 0 or 1.
  static bool SensorBitFrom(const SamplerContext& context);
  /// {"sensor_bit", bit}.
  static SamplerContext ToSamplerContext(bool sensor_bit);

 protected:
  JointActionSamples DoSample(const SamplerContext& context, int num_samples,
                              Rng& rng) const override;

 private:
  PerceptionWorld world_;
};

}  // namespace hindsight::perception
