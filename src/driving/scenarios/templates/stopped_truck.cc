// The "stopped_truck" template: a truck 10-12 m long stopped in the ego lane 60-120 m
// ahead; a stream with gaps in the lane to its left; background elsewhere.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "driving/scenarios/scene_builder.h"

namespace hindsight::scenario_templates {

Scenario StoppedTruck(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed) {
  const int lanes = rng.Bernoulli(0.6) ? 3 : 2;
  const double limit = std::array{13.9, 16.7, 20.0}[rng.Below(3)];
  const double ego_s = rng.Uniform(40.0, 70.0);
  SceneBuilder b(DrawCarriageway(rng, lanes, limit, RoadLength(ego_s, limit, o.duration_s)), &rng);
  const auto routes = SingleLaneRoutes(b, lanes);
  const int e = static_cast<int>(rng.Below(static_cast<std::uint64_t>(lanes - 1)));
  b.PlaceEgo(routes[e], ego_s, rng.Uniform(0.6, 0.9) * limit);
  const BoxSize truck = DrawTruck(rng, 10.0, 12.0);
  b.AddHuman(routes[e], 0, ego_s + rng.Uniform(60.0, 120.0), 0.0, 0.0, truck, "truck",
             Role{.stopped = true, .may_change_lanes = false});
  // The next lane: the traffic the ego must find a gap in.
  const double next_from = ego_s - rng.Uniform(40.0, 80.0);
  const int next_count = DrawInt(rng, 5, 8);
  b.AddStream(routes[e + 1], next_from, ego_s + 220.0, next_count, Range{10.0, 40.0},
              Range{0.75 * limit, 1.0 * limit});
  // Followers behind the ego.
  const double behind_from = ego_s - rng.Uniform(45.0, 70.0);
  const int behind_count = DrawInt(rng, 0, 2);
  b.AddStream(routes[e], behind_from, ego_s - 15.0, behind_count, Range{10.0, 25.0},
              Range{0.8 * b.ego_speed(), 1.0 * b.ego_speed()});
  if (lanes == 3) {
    const int other = e + 2 < lanes ? e + 2 : e - 1;
    b.AddStream(routes[other], ego_s - 60.0, ego_s + 220.0, DrawInt(rng, 1, 4), Range{20.0, 60.0},
                Range{0.75 * limit, 1.0 * limit});
  }
  b.TopUp({routes[e + 1]}, Range{ego_s - 80.0, ego_s + 200.0}, Range{0.75 * limit, limit});
  return b.Finish(params_seed, o.behavior);
}

}  // namespace hindsight::scenario_templates
