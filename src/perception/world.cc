#include "perception/world.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "core/error.h"

namespace hindsight::perception {

using socialnav::MinDistanceTo;
using socialnav::RolloutHeadings;
using socialnav::ValidateGoalSet;

namespace {
bool Finite(Point2 p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m); }
}  // namespace

std::string PerceptionWorldOptions::Validate() const {
  if (!std::isfinite(dt_s) || !(dt_s > 0.0))
    return fmt::format("dt_s = {}: must be finite and > 0", dt_s);
  if (num_steps < 1 || num_steps > 1000)
    return fmt::format("num_steps = {}: must be in [1, 1000]", num_steps);
  if (!Finite(start.position()) || !std::isfinite(start.heading_rad))
    return fmt::format("start = ({}, {}, {}): must be finite", start.x_m, start.y_m,
                       start.heading_rad);
  if (std::string why = ValidateGoalSet("goals", goals, start.position()); !why.empty()) return why;
  if (!Finite(obstacle_center))
    return fmt::format("obstacle_center = ({}, {}): must be finite", obstacle_center.x_m,
                       obstacle_center.y_m);
  if (!std::isfinite(obstacle_radius_m) || !(obstacle_radius_m > 0.0))
    return fmt::format("obstacle_radius_m = {}: must be finite and > 0", obstacle_radius_m);
  if (!std::isfinite(robot_radius_m) || !(robot_radius_m >= 0.0))
    return fmt::format("robot_radius_m = {}: must be finite and >= 0", robot_radius_m);
  if (!std::isfinite(goal_tolerance_m) || !(goal_tolerance_m > 0.0))
    return fmt::format("goal_tolerance_m = {}: must be finite and > 0", goal_tolerance_m);
  if (robot.motion != Motion::kDubins) return "robot.motion: must be kDubins";
  if (std::string why = robot.Validate(dt_s); !why.empty()) return "robot." + why;
  if (std::string why = controller.Validate(); !why.empty()) return "controller." + why;
  if (!(sensor_probability >= 0.0 && sensor_probability <= 1.0))
    return fmt::format("sensor_probability = {}: must be in [0, 1]", sensor_probability);
  return {};
}

std::string PerceptionCondition::Name() const {
  return fmt::format("obstacle_{}/sensor_{}", obstacle_present ? "present" : "absent",
                     sensor_correct ? "right" : "wrong");
}

std::array<PerceptionCondition, 4> AllPerceptionConditions() {
  return {{{true, true}, {true, false}, {false, true}, {false, false}}};
}

PerceptionWorld::PerceptionWorld(const PerceptionWorldOptions& options) : options_(options) {
  if (const std::string why = options_.Validate(); !why.empty())
    ThrowInvalid("PerceptionWorldOptions.{}", why);
  for (int g = 0; g < 2; ++g)
    nominal_[g] = RolloutHeadings(options_.robot, options_.start, options_.goals[g],
                                  options_.controller, options_.num_steps, options_.dt_s, nullptr);
}

void PerceptionWorld::CheckLength(const char* what, std::size_t n) const {
  if (n > static_cast<std::size_t>(options_.num_steps))
    ThrowInvalid("PerceptionWorld::{}: {} heading actions: must be at most num_steps = {}", what, n,
                 options_.num_steps);
}

std::vector<Point2> PerceptionWorld::Positions(std::span<const double> headings_rad) const {
  CheckLength("Positions", headings_rad.size());
  return socialnav::Positions(options_.robot, options_.start, headings_rad, options_.dt_s);
}

const std::vector<double>& PerceptionWorld::NominalHeadings(int goal) const {
  if (goal != kClearGoal && goal != kObstacleGoal)
    ThrowInvalid("PerceptionWorld::NominalHeadings: goal = {}: must be 0 or 1", goal);
  return nominal_[goal];
}

double PerceptionWorld::MinDistanceToGoal(std::span<const double> headings_rad, int goal) const {
  if (goal != kClearGoal && goal != kObstacleGoal)
    ThrowInvalid("PerceptionWorld::MinDistanceToGoal: goal = {}: must be 0 or 1", goal);
  return MinDistanceTo(Positions(headings_rad), options_.goals[goal]);
}

int PerceptionWorld::ReachedGoal(std::span<const double> headings_rad) const {
  const std::vector<Point2> path = Positions(headings_rad);
  int best = -1;
  double best_m = options_.goal_tolerance_m;
  for (int g = 0; g < 2; ++g) {
    const double d = MinDistanceTo(path, options_.goals[g]);
    if (d <= best_m) {
      best = g;
      best_m = d;
    }
  }
  return best;
}

double PerceptionWorld::ObstacleClearance(std::span<const double> headings_rad) const {
  return MinDistanceTo(Positions(headings_rad), options_.obstacle_center);
}

bool PerceptionWorld::Collides(std::span<const double> headings_rad, bool obstacle_present) const {
  // Computed even when the obstacle is absent, so bad input always throws.
  const double clearance = ObstacleClearance(headings_rad);
  return obstacle_present && clearance < options_.obstacle_radius_m + options_.robot_radius_m;
}

PerceptionDemo PerceptionWorld::Sample(bool sensor_bit, Rng& rng) const {
  PerceptionDemo demo;
  demo.sensor_bit = sensor_bit;
  demo.goal = GoalFor(sensor_bit);
  demo.headings_rad = RolloutHeadings(options_.robot, options_.start, options_.goals[demo.goal],
                                      options_.controller, options_.num_steps, options_.dt_s, &rng);
  return demo;
}

std::vector<PerceptionDemo> PerceptionWorld::Generate(int count, std::uint64_t seed) const {
  if (count < 0) ThrowInvalid("PerceptionWorld::Generate: count = {}: must be >= 0", count);
  std::vector<PerceptionDemo> demos;
  demos.reserve(count);
  for (int i = 0; i < count; ++i) {
    Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(i)));
    const bool bit = rng.Bernoulli(options_.sensor_probability);
    demos.push_back(Sample(bit, rng));
  }
  return demos;
}

// ---------------------------------------------------------------------------
// The JointSampler.

PerceptionRuleSampler::PerceptionRuleSampler(PerceptionWorld world) : world_(std::move(world)) {}

std::vector<ActionDim> PerceptionRuleSampler::robot_dims() const {
  return {{"robot_heading_rad", true}};
}

bool PerceptionRuleSampler::SensorBitFrom(const SamplerContext& context) {
  const double bit = context.Get("sensor_bit");
  if (bit != 0.0 && bit != 1.0)
    ThrowInvalid("perception_rules: context sensor_bit = {}: must be exactly 0 or 1", bit);
  return bit == 1.0;
}

SamplerContext PerceptionRuleSampler::ToSamplerContext(bool sensor_bit) {
  SamplerContext c;
  c.Set("sensor_bit", sensor_bit ? 1.0 : 0.0);
  return c;
}

JointActionSamples PerceptionRuleSampler::DoSample(const SamplerContext& context, int num_samples,
                                                   Rng& rng) const {
  const bool bit = SensorBitFrom(context);
  const std::size_t T = static_cast<std::size_t>(world_.num_steps());
  JointActionSamples out;
  out.num_samples = num_samples;
  out.horizon = world_.num_steps();
  out.robot_dims = robot_dims();
  out.values.reserve(static_cast<std::size_t>(num_samples) * T);
  for (int s = 0; s < num_samples; ++s) {
    const PerceptionDemo demo = world_.Sample(bit, rng);
    out.values.insert(out.values.end(), demo.headings_rad.begin(), demo.headings_rad.end());
  }
  return out;
}

}  // namespace hindsight::perception
