// Reactive rule-based traffic (DESIGN §2, the stand-in for BITS agents):
// IDM car-following on the bumper-to-bumper gap in which the robot counts as a
// leader, MOBIL lane changes, gap acceptance and yielding at intersections and
// merges, stopped and parked vehicles; per-driver parameters drawn from a
// named behaviour distribution ("source" for predictor training data,
// "deployment" shifted from it).
//
// Vehicles live on a LaneNetwork: each follows a route (a lane sequence along
// successors) at arc length s with a lateral offset from its lane's centre.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"
#include "core/types.h"
#include "map/lane_geometry.h"

namespace hindsight {

/// Intelligent Driver Model parameters (defaults: DESIGN §2).
struct IdmParams {
  double desired_speed_mps = 13.9;  ///< v0
  double max_accel_mps2 = 3.0;      ///< a
  double comfort_decel_mps2 = 5.0;  ///< b
  double time_gap_s = 1.5;          ///< T
  double min_gap_m = 5.0;           ///< s0
  double exponent = 4.0;            ///< δ
};

/// IDM acceleration (m/s²) at speed v behind a leader at speed v_lead with
/// bumper-to-bumper gap `gap_m` (pass gap_m = +inf for a free road):
///   a [1 − (v/v0)^δ − (s*/s)²],  s* = s0 + max(0, vT + v Δv / (2√(ab))), Δv = v − v_lead.
/// A gap <= 0 gives the maximum braking of `max_brake_mps2`. The result is
/// clamped to [−max_brake_mps2, a].
double IdmAcceleration(const IdmParams& p, double v_mps, double v_lead_mps, double gap_m,
                       double max_brake_mps2 = 9.0);

/// MOBIL lane-change parameters (defaults: DESIGN §2).
struct MobilParams {
  double politeness = 0.0;           ///< p
  double gain_threshold_mps2 = 0.2;  ///< Δa_th
  double safe_braking_mps2 = 2.0;    ///< b_safe: the new follower may brake at most this
  double right_bias_mps2 = 0.0;      ///< Δa_bias (keep-right incentive)
};

/// The MOBIL criterion for one candidate change. Accelerations are IDM
/// accelerations now (`*_now`) and after the change (`*_after`):
///   safe:      new_follower_after >= −b_safe
///   incentive: (me_after − me_now) + p [(new_follower_after − new_follower_now)
///              + (old_follower_after − old_follower_now)] > Δa_th (+ bias)
struct MobilInputs {
  double me_now = 0.0, me_after = 0.0;
  double new_follower_now = 0.0, new_follower_after = 0.0;
  double old_follower_now = 0.0, old_follower_after = 0.0;
  double bias_mps2 = 0.0;  ///< + for a change towards the preferred side
};
struct MobilDecision {
  bool safe = false;
  double incentive_mps2 = 0.0;  ///< left side of the incentive test minus the threshold
  bool change = false;          ///< safe and incentive > 0
};
MobilDecision EvaluateMobil(const MobilParams& p, const MobilInputs& in);

/// Everything that makes one driver behave as it does.
struct DriverParams {
  IdmParams idm;
  MobilParams mobil;
  double lane_change_duration_s = 3.0;  ///< lateral move from one centre to the next
  double critical_gap_s = 4.0;          ///< gap acceptance: the smallest time gap to a
                                        ///< priority vehicle it will enter in front of
  double reaction_gap_s = 0.0;          ///< extra hesitation before entering (s)
  bool reacts_to_ego = true;            ///< counts the robot as a leader / priority user
  bool stopped = false;                 ///< stands still whatever happens (broken down, parked)
  bool may_change_lanes = true;
};

/// A named distribution of DriverParams.
///   "source":     the predictors' training traffic: IDM/MOBIL near the DESIGN §2
///                 defaults with small spread; no stopped vehicles of its own.
///   "deployment": shifted: a mixture of hesitant drivers (large T, critical gap,
///                 hesitation), aggressive ones (small T and s0, high a, p < 0,
///                 large b_safe: cut-ins into small gaps), and some that ignore the
///                 robot; speeds spread wider.
class BehaviorDistribution {
 public:
  /// Throws InvalidInput naming the distribution unless it is one of Names().
  static BehaviorDistribution Named(const std::string& name);
  static std::vector<std::string> Names();
  const std::string& name() const { return name_; }
  /// Draws one driver; `speed_limit_mps` scales the desired speed.
  DriverParams Sample(Rng& rng, double speed_limit_mps) const;
  /// The distribution's typical driver (what a predictor that assumes this
  /// distribution uses for everyone): no randomness.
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
  std::vector<int> route;        ///< lane indices, each a successor of the previous
  int route_pos = 0;             ///< index into route of the current lane
  double s_m = 0.0;              ///< arc length on the current lane's curve
  double lateral_m = 0.0;        ///< offset from the current lane's centre, + left
  double speed_mps = 0.0;
  // Lane change in progress: lateral_m decays to 0 along a smooth profile.
  double lane_change_elapsed_s = -1.0;  ///< < 0 when none
  double lane_change_from_m = 0.0;      ///< lateral offset when it started
  double hesitation_left_s = 0.0;       ///< waiting time left at a give-way line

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
  double lookahead_m = 120.0;  ///< how far ahead a driver looks for leaders/conflicts
  double mobil_period_s = 1.0; ///< how often a driver reconsiders its lane
  double max_brake_mps2 = 9.0; ///< physical braking limit
  std::string Validate() const;
};

/// The human vehicles of one scene and their rules. Deterministic: Step has
/// no randomness (all randomness is in the DriverParams drawn beforehand).
class TrafficWorld {
 public:
  /// `network` must outlive the world. Throws InvalidInput for a route that
  /// is empty, names a lane out of range, or is not a successor chain.
  TrafficWorld(const LaneNetwork* network, std::vector<Vehicle> vehicles,
               const TrafficOptions& options = {});

  /// Advances every vehicle by dt_s (IDM, MOBIL, yielding), reacting to `ego`
  /// (a leader when it is in a vehicle's path ahead; a priority user at
  /// conflicts). `time_s` is the simulation time after the step (MOBIL
  /// period phase). Vehicles past the end of their route keep going straight.
  void Step(const EgoView& ego, double dt_s, double time_s);

  const std::vector<Vehicle>& vehicles() const { return vehicles_; }
  std::vector<Vehicle>& mutable_vehicles() { return vehicles_; }
  /// World pose of vehicle i: position on its lane at (s, lateral), heading
  /// of the lane plus the lane-change angle, its speed.
  State Pose(int i) const;
  const LaneNetwork& network() const { return *network_; }

  /// Builds a world from observed poses (for the IDM rollout predictor):
  /// each vehicle placed on LaneOf(pose) (skipped, returned in `unplaced`,
  /// when on no lane), route continued along successors (the successor whose
  /// direction best matches the heading and yaw rate), speed from the pose,
  /// params as given.
  static TrafficWorld FromPoses(const LaneNetwork* network, const std::vector<State>& poses,
                                const std::vector<BoxSize>& sizes,
                                const std::vector<DriverParams>& params,
                                std::vector<int>* unplaced, const TrafficOptions& options = {});

 private:
  const LaneNetwork* network_;
  std::vector<Vehicle> vehicles_;
  TrafficOptions options_;
};

}  // namespace hindsight
