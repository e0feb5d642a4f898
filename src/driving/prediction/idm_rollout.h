// The ego-conditioned reactive rollout predictor ("idm"): the traffic model
// itself (driving/traffic/traffic.h) run forward from the humans' current poses with
// the drivers a predictor trained on the source traffic would assume, once
// per candidate ego plan and joint mode, with the ego following that plan.
// It is what a perfect model of the *source* traffic predicts; deployed in
// the shifted "deployment" traffic it mispredicts.
#pragma once

#include <string>
#include <vector>

#include "driving/prediction/predictor.h"
#include "driving/traffic/traffic.h"

namespace hindsight {

/// One joint mode: how every driver of the scenario differs from the
/// distribution's Nominal driver. The same change applies to every human, so
/// mode k is one consistent scenario of the scene.
struct IdmRolloutMode {
  std::string name;                 ///< non-empty, unique among the modes
  double probability = 1.0;         ///< >= 0; the modes' probabilities sum to 1
  double time_gap_scale = 1.0;      ///< IDM T multiplied by this (> 0)
  double max_accel_scale = 1.0;     ///< IDM a multiplied by this (> 0)
  double critical_gap_add_s = 0.0;  ///< added to the gap-acceptance critical gap (s; the
                                    ///< result is clamped at 0)
  bool reacts_to_ego = true;        ///< false: every driver ignores the robot
};

/// Options of IdmRolloutPredictor. The defaults are the three modes of the
/// issue: 0 "nominal" (p 0.6), 1 "cautious" (everyone: time gap ×1.6, max
/// acceleration ×0.6, critical gap +2 s; p 0.2), 2 "inattentive" (nobody
/// reacts to the robot; p 0.2).
struct IdmRolloutOptions {
  /// The BehaviorDistribution whose Nominal driver (at each human's lane
  /// speed limit) every human is assumed to be.
  std::string behavior = "source";
  std::vector<IdmRolloutMode> modes = {
      {"nominal", 0.6},
      {"cautious", 0.2, 1.6, 0.6, 2.0, true},
      {"inattentive", 0.2, 1.0, 1.0, 0.0, false},
  };
  /// Speed limit (m/s, > 0) assumed for a lane that has none.
  double fallback_speed_limit_mps = 13.9;
  /// A human whose every observed row of the last `stationary_window_s` of
  /// its history (including now) has speed <= stationary_speed_mps, and
  /// that has no road user (human or ego) on its lane ahead within
  /// `stationary_leader_range_m`, is taken for parked / broken down and
  /// predicted to stand still (DriverParams::stopped). A stationary human
  /// with someone just ahead is queueing and follows the rules, and so is one
  /// within `stationary_waiting_zone_m` of the end of a lane that has
  /// successors: it is waiting at a give-way line (intersection, merge),
  /// not parked, and the traffic rules release it when the gap opens.
  bool hold_stationary = true;
  double stationary_waiting_zone_m = 15.0;  ///< >= 0
  double stationary_speed_mps = 0.1;        ///< >= 0
  double stationary_window_s = 1.0;         ///< >= 0
  double stationary_leader_range_m = 25.0;  ///< >= 0
  TrafficOptions traffic;                   ///< the rollout's traffic step options
  /// Empty when valid, else a message naming the field and value, e.g.
  /// `modes[1].probability = -0.2: must be finite and >= 0`, or
  /// `modes: probabilities sum to 0.9: must sum to 1 (within 1e-9)`.
  std::string Validate() const;
};

/// K = options.modes.size() joint modes per plan. For plan b and mode k the
/// humans' current poses (history.back()) are placed on the map
/// (TrafficWorld::FromPoses) and the traffic is stepped H times, step h
/// (h = 0 .. H − 1) taking the world from scene.step + h to scene.step + h + 1
/// with the robot where it is at scene.step + h (the closed loop's order:
/// humans react to the ego where it is now, then it moves): h = 0 the ego's
/// history.back(), h >= 1 plans.at(b, h − 1). Prediction row h is the
/// position after step h. Humans FromPoses cannot place (on no lane) get
/// the constant-velocity path in every mode. With no humans the prediction
/// is empty with K = 1.
///
/// Cost: one FromPoses per call, then B rollouts per mode (one when no
/// driver of the mode reacts to the robot: its rollout is the same for every
/// plan) of H traffic steps.
class IdmRolloutPredictor final : public Predictor {
 public:
  /// Throws InvalidInput when options are invalid (`idm options: ...`).
  explicit IdmRolloutPredictor(const IdmRolloutOptions& options = {});
  std::string name() const override { return "idm"; }
  const IdmRolloutOptions& options() const { return options_; }
  /// Throws InvalidInput as ValidatePredictInputs, when scene.lanes is null
  /// or when the ego's history is empty or its last row is not finite.
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override;

 private:
  IdmRolloutOptions options_;
  BehaviorDistribution behavior_;
};

}  // namespace hindsight
