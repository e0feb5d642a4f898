// TrafficWorld::FromPoses: a world built from observed poses (the IDM
// rollout predictor's view of the humans).
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "driving/traffic/traffic.h"

namespace hindsight {
namespace {

constexpr double kFromPosesLaneChange_m = 0.3;  // offsets that count as a change
constexpr double kFromPosesMoving_mps = 1.0;
constexpr double kFromPosesRouteExtra_m = 200.0;

}  // namespace

TrafficWorld TrafficWorld::FromPoses(const LaneNetwork* network, const std::vector<State>& poses,
                                     const std::vector<BoxSize>& sizes,
                                     const std::vector<DriverParams>& params,
                                     std::vector<int>* unplaced, const TrafficOptions& options) {
  if (network == nullptr) ThrowInvalid("traffic FromPoses: network is null");
  if (sizes.size() != poses.size() || params.size() != poses.size())
    ThrowInvalid("traffic FromPoses: {} poses, {} sizes, {} params: must be equal", poses.size(),
                 sizes.size(), params.size());
  std::vector<Vehicle> vehicles;
  vehicles.reserve(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const State& pose = poses[i];
    if (!(std::isfinite(pose.x_m) && std::isfinite(pose.y_m) && std::isfinite(pose.heading_rad) &&
          std::isfinite(pose.speed_mps)))
      ThrowInvalid("traffic FromPoses: pose {} is not finite", i);
    int lane = network->LaneOf(pose);
    if (lane < 0) {
      if (unplaced != nullptr) unplaced->push_back(static_cast<int>(i));
      continue;
    }
    Vehicle v;
    v.id = std::to_string(i);
    v.size = sizes[i];
    v.params = params[i];
    v.speed_mps = std::max(0.0, pose.speed_mps);
    LaneCurve::Frenet f = network->curve(lane).Project(pose.position());
    double lateral = f.lateral_m;
    bool changing = false;
    if (std::abs(lateral) > kFromPosesLaneChange_m && v.speed_mps > kFromPosesMoving_mps) {
      changing = true;
      // Heading away from the centre towards an existing neighbour: it is
      // changing into that neighbour.
      const double rel =
          WrapAngle(pose.heading_rad - network->curve(lane).SegmentHeading(f.segment));
      const int side = lateral > 0 ? network->left(lane) : network->right(lane);
      if (side >= 0 && lateral * rel > 0 && std::abs(rel) > 0.02) {
        const LaneCurve::Frenet g = network->curve(side).Project(pose.position());
        if (g.s_m >= 0 && g.s_m <= network->curve(side).length_m())
          lane = side, f = g, lateral = g.lateral_m;
      }
    }
    v.route = RouteAlongSuccessors(*network, lane, pose.heading_rad,
                                   options.lookahead_m + kFromPosesRouteExtra_m);
    v.s_m = f.s_m;
    v.lateral_m = lateral;
    if (changing) {
      v.lane_change_elapsed_s = 0.0;
      v.lane_change_from_m = lateral;
    }
    vehicles.push_back(std::move(v));
  }
  return TrafficWorld(network, std::move(vehicles), options);
}

}  // namespace hindsight
