// Reactive rule-based traffic (docs/method.md §2, the stand-in for BITS
// agents): IDM car-following in which the robot counts as a leader, MOBIL lane
// changes, gap acceptance and yielding at intersections and merges, stopped
// and parked vehicles; per-driver parameters drawn from a named behavior
// distribution ("source" for predictor training data, "deployment" shifted
// from it). Vehicles follow lane routes of a LaneNetwork at arc length s (m)
// and lateral offset (m, + left); poses are in the map's world frame.
// The rules of one step, exactly: docs/traffic.md.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "core/types.h"
#include "driving/map/lane_geometry.h"

namespace hindsight {

/// Intelligent Driver Model parameters (defaults: docs/method.md §2).
struct IdmParams {
  double desired_speed_mps = 13.9;  ///< v0, > 0
  double max_accel_mps2 = 3.0;      ///< a, > 0
  double comfort_decel_mps2 = 5.0;  ///< b, > 0
  double time_gap_s = 1.5;          ///< T, >= 0
  double min_gap_m = 5.0;           ///< s0, >= 0
  double exponent = 4.0;            ///< δ, > 0
  /// Empty when valid, else a message naming the field and value.
  std::string Validate() const;
};

/// IDM acceleration (m/s²) at speed v behind a leader at speed v_lead with
/// bumper-to-bumper gap `gap_m` (pass gap_m = +inf for a free road):
///   a [1 − (v/v0)^δ − (s*/s)²],  s* = s0 + max(0, vT + v Δv / (2√(ab))), Δv = v − v_lead.
/// A gap <= 0 gives the maximum braking of `max_brake_mps2`. The result is
/// clamped to [−max_brake_mps2, a]. Negative speeds count as 0.
double IdmAcceleration(const IdmParams& p, double v_mps, double v_lead_mps, double gap_m,
                       double max_brake_mps2 = 9.0);

/// MOBIL lane-change parameters (defaults: docs/method.md §2).
struct MobilParams {
  double politeness = 0.0;           ///< p (may be < 0: a driver that gains from others braking)
  double gain_threshold_mps2 = 0.2;  ///< Δa_th, >= 0
  double safe_braking_mps2 = 2.0;    ///< b_safe, > 0: the new follower may brake at most this
  double right_bias_mps2 = 0.0;      ///< Δa_bias >= 0 (keep-right incentive)
  std::string Validate() const;
};

/// The MOBIL criterion for one candidate change. Accelerations are IDM
/// accelerations now (`*_now`) and after the change (`*_after`):
///   safe:      new_follower_after >= −b_safe
///   incentive: (me_after − me_now) + p [(new_follower_after − new_follower_now)
///              + (old_follower_after − old_follower_now)] + bias − Δa_th > 0
/// (a missing follower contributes 0 now and after).
struct MobilInputs {
  double me_now = 0.0, me_after = 0.0;
  double new_follower_now = 0.0, new_follower_after = 0.0;
  double old_follower_now = 0.0, old_follower_after = 0.0;
  /// Added to the incentive: + for a change towards the preferred side (the
  /// world passes +right_bias_mps2 for a change to the right, − for the left).
  double bias_mps2 = 0.0;
};
struct MobilDecision {
  bool safe = false;
  double incentive_mps2 = 0.0;  ///< left side of the incentive test (threshold subtracted)
  bool change = false;          ///< safe and incentive > 0
};
MobilDecision EvaluateMobil(const MobilParams& p, const MobilInputs& in);

/// Everything that makes one driver behave as it does.
struct DriverParams {
  IdmParams idm;
  MobilParams mobil;
  double lane_change_duration_s = 3.0;  ///< lateral move from one centre to the next, > 0
  double critical_gap_s = 4.0;          ///< gap acceptance: the smallest time to the arrival
                                        ///< of a priority user (counted from its own arrival at
                                        ///< the give-way line) it will enter in front of, >= 0
  double reaction_gap_s = 0.0;          ///< hesitation (s), >= 0: after being held at a
                                        ///< give-way line, the extra wait once the gap opens
  bool reacts_to_ego = true;            ///< counts the robot as a leader / priority user
  bool stopped = false;                 ///< stands still whatever happens (broken down, parked)
  bool may_change_lanes = true;
  /// Which component of its distribution the driver came from ("normal",
  /// "hesitant", "aggressive"); informative only, the rules never read it.
  std::string style = "normal";
  /// Empty when valid, else a message naming the field and value.
  std::string Validate() const;
};

/// A named distribution of DriverParams. L is the lane's speed limit.
///   "source":     the predictors' training traffic, docs/method.md §2 defaults with
///                 modest spread (all uniform): v0 ∈ L·[0.9, 1.1], a ∈ [2.5, 3.5],
///                 b ∈ [4.5, 5.5], T ∈ [1.2, 1.8], s0 ∈ [4, 6], δ = 4, p = 0,
///                 Δa_th = 0.2, b_safe ∈ [1.5, 2.5], lane change ∈ [2.5, 3.5] s,
///                 critical gap ∈ [3.5, 4.5] s, no hesitation, all react to the
///                 robot; no stopped vehicles of its own (scenarios place them).
///   "deployment": a shifted mixture:
///     30 % "hesitant":   v0 ∈ L·[0.7, 0.9], a ∈ [1.5, 2.5], b ∈ [3, 4],
///                        T ∈ [2, 3], s0 ∈ [5, 7], p ∈ [0.2, 0.5], Δa_th = 0.5,
///                        b_safe = 1.5, lane change ∈ [4, 5] s, critical gap ∈ [6, 8] s,
///                        hesitation ∈ [1, 2.5] s, 30 % never change lanes;
///     30 % "aggressive": v0 ∈ L·[1.1, 1.3], a ∈ [3.5, 4.5], b ∈ [6, 7],
///                        T ∈ [0.5, 0.9], s0 ∈ [1.5, 2.5], p = −0.3,
///                        Δa_th ∈ [0, 0.05], b_safe ∈ [5, 7] (cut-ins into small
///                        gaps), lane change ∈ [1.5, 2.2] s, critical gap ∈ [1.5, 2.5] s,
///                        40 % ignore the robot;
///     40 % "normal":     source-like with v0 ∈ L·[0.8, 1.2], 10 % ignore the robot.
///   "deployment-hard": the case study's harder shift (docs/casestudy.md):
///     20 % "hesitant" as above;
///     60 % "aggressive": v0 ∈ L·[1.15, 1.35], a ∈ [4, 5], b ∈ [6.5, 7.5],
///                        T ∈ [0.4, 0.7], s0 ∈ [1, 2], p = −0.5, Δa_th ∈ [0, 0.02],
///                        b_safe ∈ [6, 8], lane change ∈ [1.2, 1.8] s, critical gap
///                        ∈ [1, 1.8] s, 70 % ignore the robot;
///     20 % "normal":     as above, 20 % ignore the robot.
class BehaviorDistribution {
 public:
  /// Throws InvalidInput naming the distribution unless it is one of Names().
  static BehaviorDistribution Named(const std::string& name);
  /// "source", "deployment", "deployment-hard".
  static std::vector<std::string> Names();
  const std::string& name() const { return name_; }
  /// Draws one driver; `speed_limit_mps` (> 0, else InvalidInput) scales the
  /// desired speed. Deterministic in the state of `rng`.
  DriverParams Sample(Rng& rng, double speed_limit_mps) const;
  /// The distribution's typical driver (what a predictor that assumes this
  /// distribution uses for everyone): no randomness. Each number is its
  /// mean over the distribution (mixture-weighted); flags take the majority
  /// value; style "nominal".
  DriverParams Nominal(double speed_limit_mps) const;

 private:
  explicit BehaviorDistribution(std::string name) : name_(std::move(name)) {}
  std::string name_;
};

/// One human vehicle of the traffic model.
struct Vehicle {
  std::string id;
  std::string type = "vehicle";  ///< "vehicle", "truck", ...
  BoxSize size{4.5, 1.9};
  DriverParams params;
  std::vector<int> route;  ///< lane indices, each a successor of the previous
  int route_pos = 0;       ///< index into route of the current lane
  double s_m = 0.0;        ///< arc length on the current lane's curve
  double lateral_m = 0.0;  ///< offset from the current lane's centre, + left
  double speed_mps = 0.0;
  // Lane change in progress: lateral_m decays to 0 along a smooth profile.
  double lane_change_elapsed_s = -1.0;  ///< < 0 when none
  double lane_change_from_m = 0.0;      ///< lateral offset when it started
  double hesitation_left_s = 0.0;       ///< hesitation left at a give-way line (s)
  /// The conflict lane whose give-way line this driver has decided to cross
  /// (it no longer yields there), -1 when none.
  int committed_lane = -1;

  int lane() const { return route[route_pos]; }
};

/// The robot as the traffic sees it at one instant.
struct EgoView {
  State state;
  BoxSize size{4.5, 1.9};
  bool present = true;
};

/// Options of the traffic step.
struct TrafficOptions {
  double lookahead_m = 120.0;   ///< how far ahead a driver looks for leaders/conflicts, > 0
  double mobil_period_s = 1.0;  ///< how often a driver reconsiders its lane, > 0
  double max_brake_mps2 = 9.0;  ///< physical braking limit, > 0
  /// Direction (rad) of the priority road at intersections, either way along
  /// it (0 or pi: an east-west priority road): vehicles whose give-way line
  /// lies on a lane within 30° of it go before the others. NaN (the
  /// default): no priority road, first come first served. The map does not
  /// record it; a scenario chooses it.
  double priority_axis_rad = std::numeric_limits<double>::quiet_NaN();
  std::string Validate() const;
};

/// A point where two lanes' centrelines meet (docs/traffic.md, "Gap acceptance").
struct ConflictPoint {
  double s_m = 0.0;        ///< arc length on the lane that lists it
  int other_lane = -1;     ///< the conflicting lane
  double other_s_m = 0.0;  ///< arc length of the point on the other lane
  bool merge = false;      ///< both lanes end here at a common successor
};

/// What a driver did in the last step (for tests, reports and debugging).
struct DriverStatus {
  static constexpr int kNone = -1;     ///< `leader`: no leader
  static constexpr int kEgo = -2;      ///< `leader`: the robot
  static constexpr int kVirtual = -3;  ///< `leader`: a give-way line or a lane end
  double accel_mps2 = 0.0;             ///< the acceleration applied
  int leader = kNone;                  ///< vehicle index, kEgo, kVirtual or kNone
  double gap_m = 0.0;                  ///< gap to that leader (inf when none)
  bool yielding = false;               ///< held at a give-way line this step
  bool changed_lane = false;           ///< started a lane change this step
};

/// The route a driver takes from `lane`: the lane, then repeatedly the
/// successor that runs on from the current lane's end (start within 1 m of
/// it) whose direction at its end is closest to `heading_rad` for the first
/// choice and to the current lane's end direction after that (ties to the
/// first listed), until the route is at least `min_length_m` long, a lane has
/// no such successor, or 256 lanes. Precondition: 0 <= lane < num_lanes().
std::vector<int> RouteAlongSuccessors(const LaneNetwork& network, int lane, double heading_rad,
                                      double min_length_m);

/// The human vehicles of one scene and their rules. Deterministic: Step has
/// no randomness (all randomness is in the DriverParams drawn beforehand).
/// Copies are independent worlds (cheap: the precomputed road topology is
/// shared, immutable).
class TrafficWorld {
 public:
  /// `network` must outlive the world. Throws InvalidInput for invalid
  /// options, a route that is empty, names a lane out of range, or is not a
  /// successor chain, a route_pos out of range, a non-finite s_m, lateral_m,
  /// speed, a negative speed, a size that is not > 0, or invalid params; the
  /// message names the vehicle. A vehicle whose s_m lies past the end (before
  /// the start) of its lane while its route goes on (came from) there is
  /// moved onto the next (previous) lane of its route; stopped vehicles get
  /// speed 0. Precomputes the conflict points of the map (O(segment pairs of
  /// lanes whose boxes overlap)); 25-45 µs for a generated four-way intersection.
  TrafficWorld(const LaneNetwork* network, std::vector<Vehicle> vehicles,
               const TrafficOptions& options = {});

  /// Advances every vehicle by dt_s (IDM, MOBIL, yielding), reacting to `ego`
  /// (a leader when it is in a vehicle's path ahead; a priority user at
  /// conflicts). `time_s` is the simulation time after the step (MOBIL
  /// period phase). Vehicles past the end of their route keep going straight.
  /// Throws InvalidInput unless dt_s is finite and > 0, time_s is finite
  /// and, when the ego is present, its state is finite and its size > 0.
  void Step(const EgoView& ego, double dt_s, double time_s);

  const std::vector<Vehicle>& vehicles() const { return vehicles_; }
  /// Direct access (a caller may teleport or re-parameterise vehicles; it
  /// must keep routes valid successor chains).
  std::vector<Vehicle>& mutable_vehicles() { return vehicles_; }
  /// World pose of vehicle i (0 <= i < vehicles().size()): position on its
  /// lane at (s, lateral), heading of the lane plus the lane-change yaw
  /// atan2(dlateral/dt, max(v, 1 m/s)) bounded to ±0.35 rad, its speed.
  State Pose(int i) const;
  const LaneNetwork& network() const { return *network_; }
  const TrafficOptions& options() const { return options_; }
  /// What each vehicle did in the last Step (empty before the first).
  const std::vector<DriverStatus>& status() const { return status_; }

  /// The conflict points of `lane` (a lane index), by increasing s_m.
  const std::vector<ConflictPoint>& conflicts(int lane) const;
  /// Whether `lane` ends while a neighbour continues (docs/traffic.md, "Lane ends").
  bool LaneEnds(int lane) const;

  /// Builds a world from observed poses (for the IDM rollout predictor):
  /// each vehicle placed on LaneOf(pose) (skipped, its index appended to
  /// `unplaced` when not null, when on no lane), s and lateral_m from the
  /// projection, a lateral offset > 0.3 m treated as a lane change in
  /// progress back to the centre, route RouteAlongSuccessors(lane, heading,
  /// lookahead_m + 200 m), speed max(0, pose speed), params as given. Vehicle
  /// ids are the pose indices ("0", "1", ...), in order. Throws InvalidInput
  /// when the three vectors differ in length, or as the constructor.
  static TrafficWorld FromPoses(const LaneNetwork* network, const std::vector<State>& poses,
                                const std::vector<BoxSize>& sizes,
                                const std::vector<DriverParams>& params, std::vector<int>* unplaced,
                                const TrafficOptions& options = {});

  /// The precomputed, immutable facts about the map the rules use.
  struct Topology;

 private:
  friend class TrafficStep;  // the rules of Step (world_internal.h)
  struct Scratch;
  /// Scratch buffers of Step, reused between steps; a copy starts empty.
  struct ScratchHolder {
    ScratchHolder();
    ScratchHolder(const ScratchHolder&);
    ScratchHolder& operator=(const ScratchHolder&);
    ScratchHolder(ScratchHolder&&) noexcept;
    ScratchHolder& operator=(ScratchHolder&&) noexcept;
    ~ScratchHolder();
    std::unique_ptr<Scratch> p;
  };

  const LaneNetwork* network_;
  std::vector<Vehicle> vehicles_;
  TrafficOptions options_;
  std::shared_ptr<const Topology> topology_;
  std::vector<DriverStatus> status_;
  ScratchHolder scratch_;
};

}  // namespace hindsight
