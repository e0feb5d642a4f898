// The "stop_and_go" template: dense traffic in the ego lane and a neighbour: queues of
// stopped cars (small gaps) alternating with moving platoons, headed by a
// slow leader, so the ego stops, goes and stops again as the queues
// discharge and compress. (The traffic model has no scripted braking; the
// waves come from these initial conditions.)
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "driving/scenarios/scene_builder.h"

namespace hindsight::scenario_templates {

Scenario StopAndGo(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed) {
  const int lanes = rng.Bernoulli(0.5) ? 3 : 2;
  const double limit = rng.Uniform(13.9, 20.0);
  const double ego_s = rng.Uniform(50.0, 80.0);
  SceneBuilder b(DrawCarriageway(rng, lanes, limit, RoadLength(ego_s, limit, o.duration_s)), &rng);
  const auto routes = SingleLaneRoutes(b, lanes);
  const int e = static_cast<int>(rng.Below(static_cast<std::uint64_t>(lanes)));
  b.PlaceEgo(routes[e], ego_s, rng.Uniform(4.0, 8.0));

  // A column: alternating queues and platoons up to `count` cars; its head
  // becomes a slow leader.
  auto column = [&](const std::vector<int>& route, double start_m, int count) {
    double rear = start_m;
    bool queue = rng.Bernoulli(0.5);
    int head = -1;
    while (count > 0 && !b.full()) {
      const int n = std::min(count, queue ? DrawInt(rng, 3, 5) : DrawInt(rng, 2, 3));
      const double segment_speed = queue ? 0.0 : rng.Uniform(5.0, 9.0);
      rear += queue ? rng.Uniform(15.0, 30.0) : rng.Uniform(10.0, 20.0);  // between segments
      for (int i = 0; i < n; ++i) {
        const BoxSize car = DrawCar(rng);
        const double s = rear + 0.5 * car.length_m;
        const double speed = queue ? rng.Uniform(0.0, 0.5) : segment_speed;
        if (b.AddHuman(route, 0, s, 0.0, speed, car, "vehicle", Role{})) head = b.num_humans() - 1;
        rear = s + 0.5 * car.length_m + (queue ? rng.Uniform(2.5, 4.0) : rng.Uniform(8.0, 16.0));
      }
      count -= n;
      queue = !queue;
    }
    if (head >= 0) {
      b.SetRole(head, Role{.desired_speed_mps = rng.Uniform(3.0, 6.0), .may_change_lanes = false});
    }
  };
  const double ahead_from = ego_s + rng.Uniform(0.0, 20.0);
  const int ahead_count = DrawInt(rng, 8, 10);
  column(routes[e], ahead_from, ahead_count);
  const int side = e + 1 < lanes ? e + 1 : e - 1;
  const double side_from = ego_s - rng.Uniform(20.0, 40.0);
  const int side_count = DrawInt(rng, 5, 7);
  column(routes[side], side_from, side_count);
  if (lanes == 3) {
    const int third = 3 - e - side;
    b.AddStream(routes[third], ego_s - 40.0, ego_s + 150.0, DrawInt(rng, 0, 2), Range{15.0, 40.0},
                Range{3.0, 8.0});
  }
  const double behind_from = ego_s - rng.Uniform(30.0, 45.0);
  const int behind_count = DrawInt(rng, 0, 1);
  b.AddStream(routes[e], behind_from, ego_s - 10.0, behind_count, Range{5.0, 10.0},
              Range{0.8 * b.ego_speed(), b.ego_speed()});
  b.TopUp(routes, Range{ego_s - 60.0, ego_s - 10.0}, Range{3.0, 6.0});
  return b.Finish(params_seed, o.behavior);
}

}  // namespace hindsight::scenario_templates
