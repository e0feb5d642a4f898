// The social-navigation world of docs/method.md §3 (the paper's hardware study): a
// Dubins robot must reach its goal g^R unless that would bring it close to a
// pedestrian, then it takes the backup goal; the pedestrian walks to one of
// three goals (left, straight, right) and leaks a behavior cue δ ∈ [0, 1].
//
// Frame and units: world frame, metres, seconds, headings in rad; x points from the
// robot at (0, 0) towards the pedestrian at (6, 0). Robot goal 0 lies on the robot's
// left (+y); human goals are named from the pedestrian's own point of view (its left
// is −y).
// Reference (layout, the nominal conflict table, constants and why): docs/socialnav.md,
// "Deployments" and "The world: layout and constants".
#pragma once

#include <array>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "socialnav/world/kinematics.h"

namespace hindsight::socialnav {

/// The three human goals (docs/method.md §3), from the pedestrian's point of view.
enum class HumanGoal { kLeft = 0, kStraight = 1, kRight = 2 };

inline constexpr int kNumHumanGoals = 3;
inline constexpr int kNumRobotGoals = 2;
/// Joint outcomes: human goal × robot goal reached.
inline constexpr int kNumOutcomes = kNumHumanGoals * kNumRobotGoals;

/// "left", "straight", "right".
std::string_view ToString(HumanGoal goal);

/// The joint outcome id in [0, 6): 2 · human_goal + robot_goal, i.e.
/// 0 left/goal0, 1 left/goal1, 2 straight/goal0, 3 straight/goal1,
/// 4 right/goal0, 5 right/goal1. Throws InvalidInput for a robot goal outside
/// {0, 1}.
int OutcomeId(HumanGoal human_goal, int robot_goal);

/// The human goal of outcome `id` (throws InvalidInput unless 0 <= id < 6).
HumanGoal OutcomeHumanGoal(int id);
/// The robot goal of outcome `id` (throws InvalidInput unless 0 <= id < 6).
int OutcomeRobotGoal(int id);
/// E.g. "right/goal0" (throws InvalidInput unless 0 <= id < 6).
std::string OutcomeName(int id);

/// Every constant of the social-navigation world. The defaults are the layout
/// and constants of the file comment. Units in the names; world frame.
struct SocialNavWorldOptions {
  /// Step length, s (the 2 Hz action rate); finite, > 0.
  double dt_s = 0.5;
  /// Number of action steps T; in [1, 1000].
  int num_steps = 6;

  /// Robot start pose (the robot faces +x, towards the pedestrian).
  Pose2 robot_start{0.0, 0.0, 0.0};
  /// Pedestrian start pose; its heading is the "straight" walking direction.
  Pose2 human_start{6.0, 0.0, std::numbers::pi};
  /// Robot goals: index 0 on the robot's left (+y), 1 on its right (-y).
  /// g^R (the conditioning) is one of them, the other is the backup.
  std::array<Point2, kNumRobotGoals> robot_goals{{{3.0, 3.0}, {3.0, -3.0}}};
  /// Human goals indexed by HumanGoal (left, straight, right from the
  /// pedestrian's point of view).
  std::array<Point2, kNumHumanGoals> human_goals{{{1.0, -3.0}, {1.0, 0.0}, {1.0, 3.0}}};

  /// The Dubins robot (motion must be kDubins).
  AgentModel robot{Motion::kDubins, 1.0, 1.0};
  /// The pedestrian (motion must be kWalker).
  AgentModel human{Motion::kWalker, 1.2, 0.0};
  /// The robot's noisy proportional controller towards its goal.
  HeadingController robot_controller{1.0, 0.05};
  /// The pedestrian's noisy proportional controller towards its goal.
  HeadingController human_controller{0.6, 0.05};

  /// "Close proximity": robot–human distance below this, m; finite, > 0.
  /// The robot's goal conflicts with the pedestrian's when their nominal
  /// trajectories come closer than this.
  double proximity_radius_m = 1.0;

  /// How many of the pedestrian's first heading actions the behavior cue is
  /// read from (BehaviorCue); in [1, num_steps].
  int cue_num_headings = 1;

  /// Empty when valid, else the first broken rule naming the field and its
  /// value, e.g. "num_steps = 0: must be in [1, 1000]". Rules: the above;
  /// poses and goals finite; goals pairwise distinct (within a set) and away
  /// from the agent's start (> 1e-6 m). The rules that need the nominal
  /// trajectories (the ordering of the cue anchors) are checked by the
  /// SocialNavWorld constructor.
  std::string Validate() const;
};

/// The social-navigation world: geometry, the agents' trajectories from their
/// actions, nominal (noise-free) trajectories to each goal, the conflict
/// table, outcome read-out and the behavior cue. Immutable; cheap to copy.
///
/// Actions are the agents' headings at the end of each step (kinematics.h):
/// a robot or human action trajectory is T headings, rad.
class SocialNavWorld {
 public:
  /// Throws InvalidInput when `options` fails Validate (message prefixed by
  /// "SocialNavWorldOptions."), or when the nominal first headings do not
  /// order the human goals left > straight > right in angle relative to the
  /// pedestrian's start heading (the cue mapping needs that).
  explicit SocialNavWorld(const SocialNavWorldOptions& options = {});

  const SocialNavWorldOptions& options() const { return options_; }
  int num_steps() const { return options_.num_steps; }
  double dt_s() const { return options_.dt_s; }

  /// Robot positions at t = 0..n (n + 1 points) for n <= T heading actions.
  /// Throws InvalidInput for more than T actions or a non-finite one.
  std::vector<Point2> RobotPositions(std::span<const double> robot_headings_rad) const;
  /// Pedestrian positions at t = 0..n for n <= T heading actions (as above).
  std::vector<Point2> HumanPositions(std::span<const double> human_headings_rad) const;
  /// The minimum robot–human distance over the episode, m (kinematics.h
  /// MinDistance over the step times with linear motion between them). Both
  /// action lists must have the same length n in [0, T] (throws InvalidInput).
  double MinRobotHumanDistance(std::span<const double> robot_headings_rad,
                               std::span<const double> human_headings_rad) const;
  /// MinRobotHumanDistance < proximity_radius_m.
  bool CloseProximity(std::span<const double> robot_headings_rad,
                      std::span<const double> human_headings_rad) const;

  /// The noise-free controller's T heading actions towards robot goal `goal`
  /// (throws InvalidInput unless goal is 0 or 1).
  const std::vector<double>& NominalRobotHeadings(int goal) const;
  /// The noise-free controller's T heading actions towards human goal `goal`.
  const std::vector<double>& NominalHumanHeadings(HumanGoal goal) const;
  /// The nominal minimum robot–human distance when the robot heads for
  /// `robot_goal` and the pedestrian for `human_goal`, m.
  double NominalMinDistance(HumanGoal human_goal, int robot_goal) const;
  /// NominalMinDistance < proximity_radius_m: heading for `robot_goal` would
  /// bring the robot close to the pedestrian's path (docs/method.md §3).
  bool Conflicts(HumanGoal human_goal, int robot_goal) const;

  /// The human goal an action trajectory went to: the goal whose nominal net
  /// displacement after the same number n of steps has the bearing closest
  /// (wrapped) to the trajectory's net displacement from the start. n in
  /// [1, T] (throws InvalidInput). Independent of the walking speed, so it
  /// also reads real tracks.
  HumanGoal ClassifyHumanGoal(std::span<const double> human_headings_rad) const;
  /// The robot goal an action trajectory went to (as ClassifyHumanGoal).
  int ClassifyRobotGoal(std::span<const double> robot_headings_rad) const;
  /// OutcomeId(ClassifyHumanGoal(human), ClassifyRobotGoal(robot)).
  int ClassifyOutcome(std::span<const double> robot_headings_rad,
                      std::span<const double> human_headings_rad) const;

  /// The behavior cue δ ∈ [0, 1] read from the pedestrian's first
  /// k = cue_num_headings heading actions, the hardware's rule: the angle
  /// α = CircularMean(wrap(φ_t − φ_start), t = 1..k) of the first headings
  /// relative to the straight direction (the start heading; counter-clockwise
  /// positive, i.e. towards the pedestrian's left) is mapped piecewise
  /// linearly through the anchors α_left ↦ 1/6, α_straight ↦ 1/2,
  /// α_right ↦ 5/6 (the same statistic of the three nominal trajectories, so a
  /// nominal pedestrian lands in the middle of its band of the generator's
  /// rule: left < 1/3 < straight < 2/3 < right), extrapolated linearly beyond
  /// the outer anchors and clamped to [0, 1]. With the defaults α_left =
  /// +0.324 rad (18.6°), α_straight = 0, α_right = −0.324 rad, so the band
  /// edges 1/3 and 2/3 sit at ±9.3°. Throws InvalidInput when fewer than k
  /// headings are given or one is not finite.
  double BehaviorCue(std::span<const double> human_headings_rad) const;
  /// The cue anchor α of human goal `goal`, rad (see BehaviorCue).
  double CueAnchor(HumanGoal goal) const;

 private:
  double CueAngle(std::span<const double> human_headings_rad) const;
  void CheckLength(const char* what, std::size_t n, bool allow_empty) const;

  SocialNavWorldOptions options_;
  std::array<std::vector<double>, kNumRobotGoals> nominal_robot_;
  std::array<std::vector<double>, kNumHumanGoals> nominal_human_;
  std::array<std::vector<Point2>, kNumRobotGoals> nominal_robot_xy_;  // T + 1 positions each
  std::array<std::vector<Point2>, kNumHumanGoals> nominal_human_xy_;
  std::array<std::array<double, kNumRobotGoals>, kNumHumanGoals> nominal_min_distance_m_{};
  std::array<double, kNumHumanGoals> cue_anchor_rad_{};
};

}  // namespace hindsight::socialnav
