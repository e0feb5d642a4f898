#include "socialnav/world/world.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace hindsight::socialnav {

namespace {

bool Finite(Point2 p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m); }
bool Finite(const Pose2& p) { return Finite(p.position()) && std::isfinite(p.heading_rad); }

// Index of the goal whose nominal net displacement after the same number of
// steps has the bearing closest to that of `positions` (both from `start`).
template <std::size_t N>
int ClosestByBearing(const std::vector<Point2>& positions, Point2 start,
                     const std::array<std::vector<Point2>, N>& nominal_positions) {
  const std::size_t n = positions.size() - 1;
  const double bearing = Bearing(start, positions.back());
  int best = 0;
  double best_error = 0.0;
  for (std::size_t g = 0; g < N; ++g) {
    const double error = std::abs(WrapAngle(bearing - Bearing(start, nominal_positions[g][n])));
    if (g == 0 || error < best_error) {
      best = static_cast<int>(g);
      best_error = error;
    }
  }
  return best;
}

}  // namespace

std::string_view ToString(HumanGoal goal) {
  switch (goal) {
    case HumanGoal::kLeft:
      return "left";
    case HumanGoal::kStraight:
      return "straight";
    case HumanGoal::kRight:
      return "right";
  }
  return "?";
}

int OutcomeId(HumanGoal human_goal, int robot_goal) {
  if (robot_goal < 0 || robot_goal >= kNumRobotGoals)
    ThrowInvalid("OutcomeId: robot_goal = {}: must be 0 or 1", robot_goal);
  return kNumRobotGoals * static_cast<int>(human_goal) + robot_goal;
}

namespace {
void CheckOutcome(const char* what, int id) {
  if (id < 0 || id >= kNumOutcomes)
    ThrowInvalid("{}: outcome id = {}: must be in [0, 6)", what, id);
}
}  // namespace

HumanGoal OutcomeHumanGoal(int id) {
  CheckOutcome("OutcomeHumanGoal", id);
  return static_cast<HumanGoal>(id / kNumRobotGoals);
}

int OutcomeRobotGoal(int id) {
  CheckOutcome("OutcomeRobotGoal", id);
  return id % kNumRobotGoals;
}

std::string OutcomeName(int id) {
  CheckOutcome("OutcomeName", id);
  return fmt::format("{}/goal{}", ToString(OutcomeHumanGoal(id)), OutcomeRobotGoal(id));
}

std::string SocialNavWorldOptions::Validate() const {
  if (!std::isfinite(dt_s) || !(dt_s > 0.0))
    return fmt::format("dt_s = {}: must be finite and > 0", dt_s);
  if (num_steps < 1 || num_steps > 1000)
    return fmt::format("num_steps = {}: must be in [1, 1000]", num_steps);
  if (!Finite(robot_start))
    return fmt::format("robot_start = ({}, {}, {}): must be finite", robot_start.x_m,
                       robot_start.y_m, robot_start.heading_rad);
  if (!Finite(human_start))
    return fmt::format("human_start = ({}, {}, {}): must be finite", human_start.x_m,
                       human_start.y_m, human_start.heading_rad);
  if (std::string why = ValidateGoalSet("robot_goals", robot_goals, robot_start.position());
      !why.empty())
    return why;
  if (std::string why = ValidateGoalSet("human_goals", human_goals, human_start.position());
      !why.empty())
    return why;
  if (robot.motion != Motion::kDubins) return "robot.motion: must be kDubins";
  if (std::string why = robot.Validate(dt_s); !why.empty()) return "robot." + why;
  if (human.motion != Motion::kWalker) return "human.motion: must be kWalker";
  if (std::string why = human.Validate(dt_s); !why.empty()) return "human." + why;
  if (std::string why = robot_controller.Validate(); !why.empty()) return "robot_controller." + why;
  if (std::string why = human_controller.Validate(); !why.empty()) return "human_controller." + why;
  if (!std::isfinite(proximity_radius_m) || !(proximity_radius_m > 0.0))
    return fmt::format("proximity_radius_m = {}: must be finite and > 0", proximity_radius_m);
  if (cue_num_headings < 1 || cue_num_headings > num_steps)
    return fmt::format("cue_num_headings = {}: must be in [1, num_steps = {}]", cue_num_headings,
                       num_steps);
  return {};
}

SocialNavWorld::SocialNavWorld(const SocialNavWorldOptions& options) : options_(options) {
  if (const std::string why = options_.Validate(); !why.empty())
    ThrowInvalid("SocialNavWorldOptions.{}", why);
  const int T = options_.num_steps;
  const double dt = options_.dt_s;
  for (int g = 0; g < kNumRobotGoals; ++g) {
    nominal_robot_[g] =
        RolloutHeadings(options_.robot, options_.robot_start, options_.robot_goals[g],
                        options_.robot_controller, T, dt, nullptr);
    nominal_robot_xy_[g] = RobotPositions(nominal_robot_[g]);
  }
  for (int h = 0; h < kNumHumanGoals; ++h) {
    nominal_human_[h] =
        RolloutHeadings(options_.human, options_.human_start, options_.human_goals[h],
                        options_.human_controller, T, dt, nullptr);
    nominal_human_xy_[h] = HumanPositions(nominal_human_[h]);
    for (int g = 0; g < kNumRobotGoals; ++g)
      nominal_min_distance_m_[h][g] = MinDistance(nominal_robot_xy_[g], nominal_human_xy_[h]);
    cue_anchor_rad_[h] = CueAngle(nominal_human_[h]);
  }
  const double left = cue_anchor_rad_[0], straight = cue_anchor_rad_[1], right = cue_anchor_rad_[2];
  if (!(left > straight && straight > right))
    ThrowInvalid(
        "SocialNavWorldOptions.human_goals: the nominal first headings relative to the start "
        "heading must order left > straight > right (counter-clockwise positive), got left = {} "
        "rad, straight = {} rad, right = {} rad (cue_num_headings = {})",
        left, straight, right, options_.cue_num_headings);
}

void SocialNavWorld::CheckLength(const char* what, std::size_t n, bool allow_empty) const {
  const std::size_t T = static_cast<std::size_t>(options_.num_steps);
  if (n > T || (!allow_empty && n == 0))
    ThrowInvalid("SocialNavWorld::{}: {} heading actions: must be in [{}, num_steps = {}]", what, n,
                 allow_empty ? 0 : 1, T);
}

std::vector<Point2> SocialNavWorld::RobotPositions(
    std::span<const double> robot_headings_rad) const {
  CheckLength("RobotPositions", robot_headings_rad.size(), true);
  return Positions(options_.robot, options_.robot_start, robot_headings_rad, options_.dt_s);
}

std::vector<Point2> SocialNavWorld::HumanPositions(
    std::span<const double> human_headings_rad) const {
  CheckLength("HumanPositions", human_headings_rad.size(), true);
  return Positions(options_.human, options_.human_start, human_headings_rad, options_.dt_s);
}

double SocialNavWorld::MinRobotHumanDistance(std::span<const double> robot_headings_rad,
                                             std::span<const double> human_headings_rad) const {
  if (robot_headings_rad.size() != human_headings_rad.size())
    ThrowInvalid(
        "SocialNavWorld::MinRobotHumanDistance: {} robot and {} human heading actions: must be "
        "equal",
        robot_headings_rad.size(), human_headings_rad.size());
  return MinDistance(RobotPositions(robot_headings_rad), HumanPositions(human_headings_rad));
}

bool SocialNavWorld::CloseProximity(std::span<const double> robot_headings_rad,
                                    std::span<const double> human_headings_rad) const {
  return MinRobotHumanDistance(robot_headings_rad, human_headings_rad) <
         options_.proximity_radius_m;
}

const std::vector<double>& SocialNavWorld::NominalRobotHeadings(int goal) const {
  if (goal < 0 || goal >= kNumRobotGoals)
    ThrowInvalid("SocialNavWorld::NominalRobotHeadings: goal = {}: must be 0 or 1", goal);
  return nominal_robot_[goal];
}

const std::vector<double>& SocialNavWorld::NominalHumanHeadings(HumanGoal goal) const {
  return nominal_human_[static_cast<int>(goal)];
}

double SocialNavWorld::NominalMinDistance(HumanGoal human_goal, int robot_goal) const {
  if (robot_goal < 0 || robot_goal >= kNumRobotGoals)
    ThrowInvalid("SocialNavWorld::NominalMinDistance: robot_goal = {}: must be 0 or 1", robot_goal);
  return nominal_min_distance_m_[static_cast<int>(human_goal)][robot_goal];
}

bool SocialNavWorld::Conflicts(HumanGoal human_goal, int robot_goal) const {
  return NominalMinDistance(human_goal, robot_goal) < options_.proximity_radius_m;
}

HumanGoal SocialNavWorld::ClassifyHumanGoal(std::span<const double> human_headings_rad) const {
  CheckLength("ClassifyHumanGoal", human_headings_rad.size(), false);
  return static_cast<HumanGoal>(ClosestByBearing(
      HumanPositions(human_headings_rad), options_.human_start.position(), nominal_human_xy_));
}

int SocialNavWorld::ClassifyRobotGoal(std::span<const double> robot_headings_rad) const {
  CheckLength("ClassifyRobotGoal", robot_headings_rad.size(), false);
  return ClosestByBearing(RobotPositions(robot_headings_rad), options_.robot_start.position(),
                          nominal_robot_xy_);
}

int SocialNavWorld::ClassifyOutcome(std::span<const double> robot_headings_rad,
                                    std::span<const double> human_headings_rad) const {
  return OutcomeId(ClassifyHumanGoal(human_headings_rad), ClassifyRobotGoal(robot_headings_rad));
}

double SocialNavWorld::CueAngle(std::span<const double> human_headings_rad) const {
  const std::size_t k = static_cast<std::size_t>(options_.cue_num_headings);
  if (human_headings_rad.size() < k)
    ThrowInvalid(
        "SocialNavWorld::BehaviorCue: {} heading actions: needs at least cue_num_headings = {}",
        human_headings_rad.size(), k);
  std::vector<double> relative(k);
  for (std::size_t t = 0; t < k; ++t) {
    if (!std::isfinite(human_headings_rad[t]))
      ThrowInvalid("SocialNavWorld::BehaviorCue: human_headings_rad[{}] = {}: must be finite", t,
                   human_headings_rad[t]);
    relative[t] = WrapAngle(human_headings_rad[t] - options_.human_start.heading_rad);
  }
  return CircularMean(relative);
}

double SocialNavWorld::BehaviorCue(std::span<const double> human_headings_rad) const {
  const double alpha = CueAngle(human_headings_rad);
  const double left = cue_anchor_rad_[0], straight = cue_anchor_rad_[1], right = cue_anchor_rad_[2];
  const double delta = alpha >= straight
                           ? 0.5 - (1.0 / 3.0) * (alpha - straight) / (left - straight)
                           : 0.5 + (1.0 / 3.0) * (straight - alpha) / (straight - right);
  return std::clamp(delta, 0.0, 1.0);
}

double SocialNavWorld::CueAnchor(HumanGoal goal) const {
  return cue_anchor_rad_[static_cast<int>(goal)];
}

}  // namespace hindsight::socialnav
