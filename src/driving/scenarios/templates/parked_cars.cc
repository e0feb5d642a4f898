// The "parked_cars" template: 3-7 stopped cars along the curb of lane 0; the ego in the
// curb lane (it must go around them) or beside it; moving traffic beside.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "driving/scenarios/scene_builder.h"

namespace hindsight::scenario_templates {

Scenario ParkedCars(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed) {
  const int lanes = rng.Bernoulli(0.5) ? 3 : 2;
  const double limit = rng.Uniform(11.1, 16.7);
  const double ego_s = rng.Uniform(40.0, 60.0);
  SceneBuilder b(DrawCarriageway(rng, lanes, limit, RoadLength(ego_s, limit, o.duration_s)), &rng);
  const auto routes = SingleLaneRoutes(b, lanes);
  const int e = rng.Bernoulli(0.5) ? 0 : 1;
  b.PlaceEgo(routes[e], ego_s, rng.Uniform(0.6, 0.9) * limit);
  // Parked: pushed towards the curb, 0.15 m inside the lane edge.
  const double curb_width = b.net().width_m(routes[0].front());
  const int parked = DrawInt(rng, 3, 7);
  double rear = ego_s + rng.Uniform(20.0, 50.0);
  for (int i = 0; i < parked; ++i) {
    const bool van = rng.Bernoulli(0.15);
    const BoxSize size = van ? BoxSize{rng.Uniform(5.5, 6.5), 2.1} : DrawCar(rng);
    const double s = rear + 0.5 * size.length_m;
    const double lateral = -(0.5 * (curb_width - size.width_m) - 0.15);
    b.AddHuman(routes[0], 0, s, lateral, 0.0, size, "vehicle",
               Role{.stopped = true, .may_change_lanes = false});
    rear = s + 0.5 * size.length_m + rng.Uniform(6.0, 40.0);
  }
  const double beside_from = ego_s - rng.Uniform(40.0, 70.0);
  const int beside_count = DrawInt(rng, 2, 5);
  b.AddStream(routes[1], beside_from, ego_s + 200.0, beside_count, Range{12.0, 45.0},
              Range{0.7 * limit, 1.0 * limit});
  if (lanes == 3) {
    b.AddStream(routes[2], ego_s - 60.0, ego_s + 200.0, DrawInt(rng, 1, 3), Range{15.0, 60.0},
                Range{0.7 * limit, 1.0 * limit});
  }
  const double behind_from = ego_s - rng.Uniform(40.0, 60.0);
  const int behind_count = DrawInt(rng, 0, 1);
  b.AddStream(routes[e], behind_from, ego_s - 15.0, behind_count, Range{5.0, 15.0},
              Range{0.8 * b.ego_speed(), 1.0 * b.ego_speed()});
  b.TopUp({routes[1]}, Range{ego_s - 80.0, ego_s + 200.0}, Range{0.7 * limit, limit});
  return b.Finish(params_seed, o.behavior);
}

}  // namespace hindsight::scenario_templates
