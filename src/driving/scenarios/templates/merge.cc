// The "merge" template: the ego on the rightmost main lane reaching the acceleration
// lane in 2-7 s; ramp vehicles timed to arrive about then; main traffic
// ahead, behind and in the lane(s) to the left.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "driving/map/road_generators.h"
#include "driving/scenarios/scene_builder.h"

namespace hindsight::scenario_templates {

Scenario Merge(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed) {
  MergeOptions mo;
  mo.main_lanes = rng.Bernoulli(0.7) ? 2 : 3;
  mo.speed_limit_mps = rng.Uniform(20.0, 25.0);
  mo.ramp_speed_limit_mps = rng.Uniform(15.0, 20.0);
  mo.merge_start_m = 250.0;
  mo.merge_length_m = rng.Uniform(80.0, 150.0);
  mo.ramp_length_m = 150.0;
  mo.length_m = mo.merge_start_m + mo.merge_length_m + 1.1 * mo.speed_limit_mps * o.duration_s;
  SceneBuilder b(MakeOnRampMerge(mo), &rng);
  const double limit = mo.speed_limit_mps;
  const int m0 = b.Lane("m0"), ramp = b.Lane("ramp"), accel = b.Lane("accel");
  const double ego_speed = rng.Uniform(0.75, 0.9) * limit;
  const double ego_arrival_s = rng.Uniform(2.0, 7.0);
  const double ego_s = std::max(20.0, mo.merge_start_m - ego_speed * ego_arrival_s);
  b.PlaceEgo(b.RouteFrom(m0), ego_s, ego_speed);

  // Ramp: the first vehicle timed to the acceleration lane's start.
  const double ramp_speed = rng.Uniform(0.7, 1.0) * mo.ramp_speed_limit_mps;
  const double ramp_len = b.Length(ramp);
  double s = ramp_len - ramp_speed * (ego_arrival_s + rng.Uniform(-1.5, 1.5));
  s = std::clamp(s, 5.0, ramp_len - 3.0);
  const int on_ramp = DrawInt(rng, 2, 4);
  for (int i = 0; i < on_ramp && s > 3.0; ++i) {
    const BoxSize car = DrawCar(rng);
    std::vector<int> route = b.RouteFrom(ramp);
    const double speed = rng.Uniform(0.9, 1.0) * ramp_speed;
    b.AddHuman(std::move(route), 0, s, 0.0, speed, car, "vehicle", Role{});
    s -= car.length_m + rng.Uniform(8.0, 25.0);
  }
  if (rng.Bernoulli(0.5)) {  // one already on the acceleration lane
    std::vector<int> route = b.RouteFrom(accel);
    const double accel_s = rng.Uniform(5.0, 0.5 * b.Length(accel));
    const double speed = rng.Uniform(0.7, 0.9) * limit;
    const BoxSize car = DrawCar(rng);
    b.AddHuman(std::move(route), 0, accel_s, 0.0, speed, car, "vehicle", Role{});
  }
  // Main road: ahead of and behind the ego, and the lanes to the left.
  const std::vector<int> main_route = b.RouteFrom(m0);
  const double ahead_from = ego_s + rng.Uniform(15.0, 45.0);
  const int ahead_count = DrawInt(rng, 1, 3);
  b.AddStream(main_route, ahead_from, b.Length(m0) - 5.0, ahead_count, Range{15.0, 50.0},
              Range{0.8 * limit, 1.0 * limit});
  const double behind_from = ego_s - rng.Uniform(50.0, 80.0);
  const int behind_count = DrawInt(rng, 0, 2);
  b.AddStream(main_route, behind_from, ego_s - 15.0, behind_count, Range{10.0, 30.0},
              Range{0.9 * ego_speed, 1.0 * ego_speed});
  std::vector<std::vector<int>> left_routes;
  for (int lane = 1; lane < mo.main_lanes; ++lane) {
    left_routes.push_back(b.RouteFrom(b.Lane(fmt::format("m{}", lane))));
    b.AddStream(left_routes.back(), std::max(0.0, ego_s - 80.0), ego_s + 200.0, DrawInt(rng, 2, 5),
                Range{12.0, 45.0}, Range{0.8 * limit, 1.0 * limit});
  }
  b.TopUpWith([&] {
    const std::vector<int>& route = left_routes[rng.Below(left_routes.size())];
    const double s_i = rng.Uniform(std::max(5.0, ego_s - 80.0), ego_s + 200.0);
    const double speed = rng.Uniform(0.8, 1.0) * limit;
    const BoxSize car = DrawCar(rng);
    b.AddHuman(route, 0, s_i, 0.0, speed, car, "vehicle", Role{});
  });
  return b.Finish(params_seed, o.behavior);
}

}  // namespace hindsight::scenario_templates
