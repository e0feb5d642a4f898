// The "lane_changes" template: the ego in the middle of three lanes; in each neighbour
// lane a slow vehicle ahead with faster cars close behind it (MOBIL moves
// them into the ego lane, which is freer); in half the scenes one car is
// already changing into the ego lane just ahead of it.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "driving/scenarios/scene_builder.h"

namespace hindsight::scenario_templates {

Scenario LaneChanges(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed) {
  const double limit = rng.Uniform(16.7, 25.0);
  const double ego_s = rng.Uniform(60.0, 90.0);
  SceneBuilder b(DrawCarriageway(rng, 3, limit, RoadLength(ego_s, limit, o.duration_s)), &rng);
  const auto routes = SingleLaneRoutes(b, 3);
  b.PlaceEgo(routes[1], ego_s, rng.Uniform(0.75, 0.9) * limit);
  const double ego_speed = b.ego_speed();
  if (rng.Bernoulli(0.5)) {
    const int from = rng.Bernoulli(0.5) ? 0 : 2;
    const double offset = (from == 0 ? -1.0 : 1.0) * b.net().width_m(routes[1].front());
    const double s = ego_s + rng.Uniform(18.0, 35.0);
    const double speed = rng.Uniform(0.8, 1.0) * ego_speed;
    const BoxSize car = DrawCar(rng);
    b.AddHuman(routes[1], 0, s, offset, speed, car, "vehicle", Role{}, /*changing_lane=*/true);
  }
  const double lead_s = ego_s + rng.Uniform(70.0, 110.0);
  const double lead_speed = rng.Uniform(0.85, 1.0) * limit;
  b.AddCar(routes[1], lead_s, lead_speed);
  for (int lane : {0, 2}) {
    const bool truck = rng.Bernoulli(0.5);
    const BoxSize size = truck ? DrawTruck(rng, 8.0, 12.0) : DrawCar(rng);
    const double slow = rng.Uniform(0.35, 0.55) * limit;
    // Where it clears the cut-in car (a few draws; the last one further on).
    double s = 0.0;
    for (int tries = 0; tries < 8; ++tries) {
      s = ego_s + rng.Uniform(lane == 0 ? 25.0 : 40.0, lane == 0 ? 60.0 : 80.0) + 5.0 * tries;
      if (b.AddHuman(routes[lane], 0, s, 0.0, slow, size, truck ? "truck" : "vehicle",
                     Role{.desired_speed_mps = slow, .may_change_lanes = false}))
        break;
    }
    // Faster cars closing in on it from behind (2-5 m/s faster, 12-25 m
    // back: room to brake), held up below their desired speed.
    double front = s - 0.5 * size.length_m;
    const int followers = DrawInt(rng, 1, 2);
    for (int i = 0; i < followers; ++i) {
      const BoxSize car = DrawCar(rng);
      const double si = front - rng.Uniform(12.0, 25.0) - 0.5 * car.length_m;
      b.AddHuman(routes[lane], 0, si, 0.0, slow + rng.Uniform(2.0, 5.0), car, "vehicle", Role{});
      front = si - 0.5 * car.length_m;
    }
  }
  for (int lane : {0, 1, 2}) {
    if (rng.Bernoulli(0.5)) {
      const double s = ego_s - rng.Uniform(15.0, 60.0);
      const double speed = rng.Uniform(0.8, 1.0) * ego_speed;
      b.AddCar(routes[lane], s, speed);
    }
  }
  b.TopUp({routes[0], routes[2]}, Range{ego_s - 80.0, ego_s - 15.0},
          Range{0.8 * ego_speed, ego_speed});
  return b.Finish(params_seed, o.behavior);
}

}  // namespace hindsight::scenario_templates
