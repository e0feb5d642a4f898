#include "learned/predictor/features.h"

#include <algorithm>
#include <cmath>

#include "driving/traffic/traffic.h"

namespace hindsight::learned {
namespace {

constexpr double kRouteLookahead_m = kLaneSpacing_m * (kLanePoints - 1);

// History rows of `track` in the frame `frame` into out[kHistoryRows x
// kHistoryValues] (zero where there is no observed row).
void EncodeHistory(const AgentTrack& track, const Frame& frame, float* out) {
  std::fill(out, out + kHistoryRows * kHistoryValues, 0.0f);
  const int n = static_cast<int>(track.history.size());
  const int rows = std::min(n, kHistoryRows);
  for (int r = 0; r < rows; ++r) {
    const int i = n - rows + r;  // history index
    if (!track.observed.empty() && track.observed[i] == 0) continue;
    const State& s = track.history[i];
    if (!(std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.heading_rad) &&
          std::isfinite(s.speed_mps)))
      continue;
    const Point2 p = frame.ToLocal(s.position());
    const double dpsi = s.heading_rad - frame.heading_rad;
    float* row = out + (kHistoryRows - rows + r) * kHistoryValues;
    row[0] = static_cast<float>(p.x_m / kHistoryScale_m);
    row[1] = static_cast<float>(p.y_m / kHistoryScale_m);
    row[2] = static_cast<float>(std::cos(dpsi));
    row[3] = static_cast<float>(std::sin(dpsi));
    row[4] = static_cast<float>(s.speed_mps / kHistoryScale_m);
    row[5] = 1.0f;
  }
}

// The map part of an agent's features: scalars then lane points.
void EncodeMap(const LaneNetwork* lanes, const State& now, const Frame& frame, float* out) {
  std::fill(out, out + kMapScalars + 2 * kLanePoints, 0.0f);
  if (lanes == nullptr || lanes->num_lanes() == 0) return;
  const int lane = lanes->LaneOf(now);
  if (lane < 0) return;
  const LaneCurve& curve = lanes->curve(lane);
  const LaneCurve::Frenet f = curve.Project(now.position());
  const double dpsi = now.heading_rad - curve.HeadingAt(f.s_m);
  const double limit = lanes->speed_limit_mps(lane, 0.0);
  const std::vector<int> route =
      RouteAlongSuccessors(*lanes, lane, now.heading_rad, f.s_m + kRouteLookahead_m);
  double route_length = -f.s_m;
  for (int l : route) route_length += lanes->curve(l).length_m();
  out[0] = 1.0f;
  out[1] = static_cast<float>(f.lateral_m / 2.0);
  out[2] = static_cast<float>(std::sin(dpsi));
  out[3] = static_cast<float>(std::cos(dpsi));
  out[4] = static_cast<float>(lanes->width_m(lane) / 4.0);
  out[5] = lanes->left(lane) >= 0 ? 1.0f : 0.0f;
  out[6] = lanes->right(lane) >= 0 ? 1.0f : 0.0f;
  out[7] = static_cast<float>(std::isfinite(limit) ? limit / 20.0 : 0.0);
  out[8] = static_cast<float>(std::clamp(route_length / 80.0, 0.0, 1.0));
  // Points every kLaneSpacing_m along the route from the foot point; past the
  // route's end the last lane is extended (LaneCurve extrapolates).
  std::size_t r = 0;
  double s = f.s_m;
  for (int j = 0; j < kLanePoints; ++j) {
    while (r + 1 < route.size() && s > lanes->curve(route[r]).length_m()) {
      s -= lanes->curve(route[r]).length_m();
      ++r;
    }
    const Point2 p = frame.ToLocal(lanes->curve(route[r]).PointAt(s));
    out[kMapScalars + 2 * j] = static_cast<float>(p.x_m / 20.0);
    out[kMapScalars + 2 * j + 1] = static_cast<float>(p.y_m / 20.0);
    s += kLaneSpacing_m;
  }
}

}  // namespace

Point2 Frame::ToLocal(const Point2& p) const {
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  const double dx = p.x_m - x_m, dy = p.y_m - y_m;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Point2 Frame::ToWorld(const Point2& local) const {
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  return {x_m + c * local.x_m - s * local.y_m, y_m + s * local.x_m + c * local.y_m};
}

SceneFeatures FeaturizeScene(const SceneSnapshot& scene) {
  SceneFeatures f;
  const int A = static_cast<int>(scene.humans.size());
  f.num_agents = A;
  f.agents.assign(static_cast<std::size_t>(A) * kAgentFeatures, 0.0f);
  f.poses.assign(static_cast<std::size_t>(A) * kPoseValues, 0.0f);
  f.ego_history.assign(kHistoryRows * kHistoryValues, 0.0f);
  f.agent_frames.resize(A);
  f.ego_frame = scene.ego.history.empty() ? Frame{} : Frame::Of(scene.ego.history.back());
  if (!scene.ego.history.empty()) EncodeHistory(scene.ego, f.ego_frame, f.ego_history.data());
  for (int a = 0; a < A; ++a) {
    const AgentTrack& t = scene.humans[a];
    const State& now = t.history.back();
    const Frame frame = Frame::Of(now);
    f.agent_frames[a] = frame;
    float* row = f.agents.data() + static_cast<std::size_t>(a) * kAgentFeatures;
    EncodeHistory(t, frame, row);
    row += kHistoryRows * kHistoryValues;
    row[0] = static_cast<float>(t.size.length_m / 5.0);
    row[1] = static_cast<float>(t.size.width_m / 5.0);
    EncodeMap(scene.lanes, now, frame, row + 2);
    const Point2 p = f.ego_frame.ToLocal(now.position());
    const double dpsi = now.heading_rad - f.ego_frame.heading_rad;
    float* pose = f.poses.data() + static_cast<std::size_t>(a) * kPoseValues;
    pose[0] = static_cast<float>(p.x_m / kPoseScale_m);
    pose[1] = static_cast<float>(p.y_m / kPoseScale_m);
    pose[2] = static_cast<float>(std::cos(dpsi));
    pose[3] = static_cast<float>(std::sin(dpsi));
  }
  return f;
}

std::vector<float> FeaturizePlans(const State& ego_now, const EgoPlans& plans) {
  const Frame frame = Frame::Of(ego_now);
  std::vector<float> out(static_cast<std::size_t>(plans.num_plans) * plans.horizon * kPlanValues);
  for (int b = 0; b < plans.num_plans; ++b)
    for (int h = 0; h < plans.horizon; ++h) {
      const State& s = plans.at(b, h);
      const Point2 p = frame.ToLocal(s.position());
      const double dpsi = s.heading_rad - frame.heading_rad;
      float* row = out.data() + (static_cast<std::size_t>(b) * plans.horizon + h) * kPlanValues;
      row[0] = static_cast<float>(p.x_m / kPlanScale_m);
      row[1] = static_cast<float>(p.y_m / kPlanScale_m);
      row[2] = static_cast<float>(std::cos(dpsi));
      row[3] = static_cast<float>(std::sin(dpsi));
      row[4] = static_cast<float>(s.speed_mps / kPlanScale_m);
    }
  return out;
}

}  // namespace hindsight::learned
