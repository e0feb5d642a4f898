// The learned predictor's inputs (torch-free): what a scene looks like to the
// network, as flat float arrays. One featurizer serves training (samples from
// logs), evaluation and the closed loop, so the model sees the same numbers
// everywhere; a user's TorchScript model gets the same arrays (docs/learned.md
// documents the layout).
//
// Frames. Every agent's own features are in its AGENT FRAME: origin at its
// position now, x along its heading now. Poses of agents and the ego plan are
// in the EGO FRAME (the ego's pose now). Predicted futures come back in the
// agent frame and are turned into world positions with AgentFrame.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.h"
#include "driving/prediction/predictor.h"

namespace hindsight::learned {

/// History rows per agent: now and the 10 steps before it (1 s at 0.1 s).
inline constexpr int kHistoryRows = 11;
/// Values per history row: x/10, y/10 (m, agent frame), cos and sin of the
/// heading relative to now, speed/10 (m/s), observed (0 or 1). Rows before
/// the agent's first observation and unobserved rows are all zero.
inline constexpr int kHistoryValues = 6;
/// Centreline points ahead of the agent along its route.
inline constexpr int kLanePoints = 10;
/// Spacing of those points (m), from the agent's foot point on its lane.
inline constexpr double kLaneSpacing_m = 8.0;
/// Map scalars: on a lane (0/1), lateral offset/2 (m), sin and cos of the
/// heading relative to the lane, lane width/4 (m), has a left neighbour,
/// has a right neighbour, speed limit/20 (m/s; 0 when none), route length
/// ahead/80 (m, clamped to [0, 1]).
inline constexpr int kMapScalars = 9;
/// Per-agent feature vector: history [kHistoryRows x kHistoryValues], size
/// (length/5, width/5), map scalars, lane points (x/20, y/20, agent frame).
inline constexpr int kAgentFeatures =
    kHistoryRows * kHistoryValues + 2 + kMapScalars + 2 * kLanePoints;
/// Pose of an agent now in the ego frame: x/50, y/50 (m), cos, sin of heading.
inline constexpr int kPoseValues = 4;
/// Values per ego-plan row (ego frame): x/10, y/10 (m), cos, sin, speed/10.
inline constexpr int kPlanValues = 5;
/// Scales of the encodings above (the model undoes them where it needs metres).
inline constexpr double kHistoryScale_m = 10.0;
inline constexpr double kPoseScale_m = 50.0;
inline constexpr double kPlanScale_m = 10.0;

/// A rigid frame (origin, heading) and the transforms into and out of it.
struct Frame {
  double x_m = 0.0, y_m = 0.0, heading_rad = 0.0;
  static Frame Of(const State& s) { return {s.x_m, s.y_m, s.heading_rad}; }
  /// World point -> frame coordinates.
  Point2 ToLocal(const Point2& p) const;
  /// Frame coordinates -> world point.
  Point2 ToWorld(const Point2& local) const;
};

/// One scene as the network sees it: A humans and the ego now.
struct SceneFeatures {
  int num_agents = 0;               ///< A (>= 0)
  std::vector<float> agents;        ///< [A, kAgentFeatures]
  std::vector<float> poses;         ///< [A, kPoseValues]
  std::vector<float> ego_history;   ///< [kHistoryRows, kHistoryValues], ego frame
  std::vector<Frame> agent_frames;  ///< [A]: to turn predictions into world points
  Frame ego_frame;
};

/// Features of every human of `scene` (in order) and of the ego; each
/// track's last history row is its "now" (the interface's contract). The map
/// part uses scene.lanes (all map values zero when it is null or the agent is
/// on no lane). Non-finite or unobserved history rows are encoded as missing.
/// Precondition: `scene` passed ValidatePredictInputs (every track non-empty,
/// its last row finite).
SceneFeatures FeaturizeScene(const SceneSnapshot& scene);

/// The ego plans in the ego frame of `ego_now`: [B, H, kPlanValues].
std::vector<float> FeaturizePlans(const State& ego_now, const EgoPlans& plans);

}  // namespace hindsight::learned
