#include "socialnav/world/kinematics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "dynamics/dynamics.h"

namespace hindsight::socialnav {

namespace {

constexpr double kPi = std::numbers::pi;

void CheckDt(const char* what, double dt_s) {
  if (!std::isfinite(dt_s) || !(dt_s > 0.0))
    ThrowInvalid("{}: dt_s = {}: must be finite and > 0", what, dt_s);
}

void CheckFinite(const char* what, std::span<const double> headings_rad) {
  for (std::size_t t = 0; t < headings_rad.size(); ++t)
    if (!std::isfinite(headings_rad[t]))
      ThrowInvalid("{}: headings_rad[{}] = {}: must be finite", what, t, headings_rad[t]);
}

bool Finite(const Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.heading_rad);
}

}  // namespace

double AgentModel::MaxTurnPerStep(double dt_s) const {
  return motion == Motion::kDubins ? max_turn_rate_radps * dt_s : kPi;
}

std::string AgentModel::Validate(double dt_s) const {
  if (!std::isfinite(speed_mps) || !(speed_mps > 0.0))
    return fmt::format("speed_mps = {}: must be finite and > 0", speed_mps);
  if (motion == Motion::kDubins) {
    if (!std::isfinite(max_turn_rate_radps) || !(max_turn_rate_radps > 0.0))
      return fmt::format("max_turn_rate_radps = {}: must be finite and > 0", max_turn_rate_radps);
    if (!(max_turn_rate_radps * dt_s < kPi))
      return fmt::format(
          "max_turn_rate_radps = {}: max_turn_rate_radps * dt_s = {} must be < pi (dt_s = {})",
          max_turn_rate_radps, max_turn_rate_radps * dt_s, dt_s);
  }
  return {};
}

std::string HeadingController::Validate() const {
  if (!(gain > 0.0 && gain <= 1.0)) return fmt::format("gain = {}: must be in (0, 1]", gain);
  if (!std::isfinite(noise_stddev_rad) || !(noise_stddev_rad >= 0.0))
    return fmt::format("noise_stddev_rad = {}: must be finite and >= 0", noise_stddev_rad);
  return {};
}

std::string ValidateGoalSet(std::string_view field, std::span<const Point2> goals, Point2 start) {
  constexpr double kMinSeparationM = 1e-6;
  auto distance = [](Point2 a, Point2 b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); };
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const Point2 g = goals[i];
    if (!std::isfinite(g.x_m) || !std::isfinite(g.y_m))
      return fmt::format("{}[{}] = ({}, {}): must be finite", field, i, g.x_m, g.y_m);
    if (!(distance(g, start) > kMinSeparationM))
      return fmt::format("{}[{}] = ({}, {}): must differ from the start ({}, {})", field, i, g.x_m,
                         g.y_m, start.x_m, start.y_m);
    for (std::size_t j = 0; j < i; ++j)
      if (!(distance(g, goals[j]) > kMinSeparationM))
        return fmt::format("{}[{}] = ({}, {}): must differ from {}[{}]", field, i, g.x_m, g.y_m,
                           field, j);
  }
  return {};
}

double Bearing(Point2 a, Point2 b) {
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  if (dx == 0.0 && dy == 0.0) return 0.0;
  return WrapAngle(std::atan2(dy, dx));
}

double CircularMean(std::span<const double> angles_rad) {
  double s = 0.0, c = 0.0;
  for (double a : angles_rad) {
    s += std::sin(a);
    c += std::cos(a);
  }
  if (s == 0.0 && c == 0.0) return 0.0;
  return WrapAngle(std::atan2(s, c));
}

double ControlledHeading(double heading_rad, Point2 position, Point2 goal,
                         const HeadingController& controller, double max_turn_per_step_rad,
                         double standard_normal) {
  const bool at_goal = position.x_m == goal.x_m && position.y_m == goal.y_m;
  const double error = at_goal ? 0.0 : WrapAngle(Bearing(position, goal) - heading_rad);
  const double turn =
      std::clamp(controller.gain * error + controller.noise_stddev_rad * standard_normal,
                 -max_turn_per_step_rad, max_turn_per_step_rad);
  return WrapAngle(heading_rad + turn);
}

Pose2 Advance(const AgentModel& model, const Pose2& pose, double next_heading_rad, double dt_s) {
  const double next = WrapAngle(next_heading_rad);
  if (model.motion == Motion::kWalker) {
    const double step_m = model.speed_mps * dt_s;
    return {pose.x_m + step_m * std::cos(next), pose.y_m + step_m * std::sin(next), next};
  }
  // The exact constant-turn arc of the unicycle (dynamics/), at constant speed.
  const double turn_rate_radps = WrapAngle(next - pose.heading_rad) / dt_s;
  FeasibilityLimits limits;
  limits.min_speed_mps = 0.0;
  limits.max_speed_mps = model.speed_mps;
  const State end = StepUnicycle({pose.x_m, pose.y_m, pose.heading_rad, model.speed_mps},
                                 {0.0, turn_rate_radps}, dt_s, limits);
  return {end.x_m, end.y_m, next};
}

std::vector<Point2> Positions(const AgentModel& model, const Pose2& start,
                              std::span<const double> headings_rad, double dt_s) {
  CheckDt("Positions", dt_s);
  if (const std::string why = model.Validate(dt_s); !why.empty())
    ThrowInvalid("Positions: model.{}", why);
  if (!Finite(start))
    ThrowInvalid("Positions: start = ({}, {}, {}): must be finite", start.x_m, start.y_m,
                 start.heading_rad);
  CheckFinite("Positions", headings_rad);
  std::vector<Point2> out;
  out.reserve(headings_rad.size() + 1);
  Pose2 pose = start;
  out.push_back(pose.position());
  for (double heading : headings_rad) {
    pose = Advance(model, pose, heading, dt_s);
    out.push_back(pose.position());
  }
  return out;
}

double MaxTurnRate(double start_heading_rad, std::span<const double> headings_rad, double dt_s) {
  CheckDt("MaxTurnRate", dt_s);
  if (!std::isfinite(start_heading_rad))
    ThrowInvalid("MaxTurnRate: start_heading_rad = {}: must be finite", start_heading_rad);
  CheckFinite("MaxTurnRate", headings_rad);
  double previous = start_heading_rad, worst = 0.0;
  for (double heading : headings_rad) {
    worst = std::max(worst, std::abs(WrapAngle(heading - previous)) / dt_s);
    previous = heading;
  }
  return worst;
}

std::vector<double> RolloutHeadings(const AgentModel& model, const Pose2& start, Point2 goal,
                                    const HeadingController& controller, int num_steps, double dt_s,
                                    Rng* rng) {
  if (num_steps < 0) ThrowInvalid("RolloutHeadings: num_steps = {}: must be >= 0", num_steps);
  CheckDt("RolloutHeadings", dt_s);
  if (const std::string why = model.Validate(dt_s); !why.empty())
    ThrowInvalid("RolloutHeadings: model.{}", why);
  if (const std::string why = controller.Validate(); !why.empty())
    ThrowInvalid("RolloutHeadings: controller.{}", why);
  if (!Finite(start) || !std::isfinite(goal.x_m) || !std::isfinite(goal.y_m))
    ThrowInvalid("RolloutHeadings: start ({}, {}, {}) and goal ({}, {}) must be finite", start.x_m,
                 start.y_m, start.heading_rad, goal.x_m, goal.y_m);
  const double max_turn = model.MaxTurnPerStep(dt_s);
  std::vector<double> headings;
  headings.reserve(num_steps);
  Pose2 pose{start.x_m, start.y_m, WrapAngle(start.heading_rad)};
  for (int t = 0; t < num_steps; ++t) {
    const double noise = rng != nullptr ? rng->Normal() : 0.0;
    const double next =
        ControlledHeading(pose.heading_rad, pose.position(), goal, controller, max_turn, noise);
    headings.push_back(next);
    pose = Advance(model, pose, next, dt_s);
  }
  return headings;
}

NearestApproach FindNearestApproach(std::span<const Point2> a, std::span<const Point2> b) {
  if (a.size() != b.size() || a.empty())
    ThrowInvalid("MinDistance: a.size() = {}, b.size() = {}: must be equal and >= 1", a.size(),
                 b.size());
  auto rel = [&](std::size_t i) { return Point2{a[i].x_m - b[i].x_m, a[i].y_m - b[i].y_m}; };
  NearestApproach best{std::hypot(rel(0).x_m, rel(0).y_m), 0, 0.0};
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    // r(s) = r0 + s (r1 - r0), s in [0, 1]: |r(s)|² is minimal at
    // s* = clamp(-r0·d / |d|², 0, 1).
    const Point2 r0 = rel(i), r1 = rel(i + 1);
    const double dx = r1.x_m - r0.x_m, dy = r1.y_m - r0.y_m;
    const double dd = dx * dx + dy * dy;
    const double s = dd > 0.0 ? std::clamp(-(r0.x_m * dx + r0.y_m * dy) / dd, 0.0, 1.0) : 0.0;
    const double d = std::hypot(r0.x_m + s * dx, r0.y_m + s * dy);
    if (d < best.distance_m) best = {d, i, s};
  }
  return best;
}

double MinDistance(std::span<const Point2> a, std::span<const Point2> b) {
  return FindNearestApproach(a, b).distance_m;
}

double MinDistanceTo(std::span<const Point2> path, Point2 p) {
  if (path.empty()) ThrowInvalid("MinDistanceTo: path is empty: must have >= 1 point");
  const std::vector<Point2> fixed(path.size(), p);
  return MinDistance(path, fixed);
}

}  // namespace hindsight::socialnav
