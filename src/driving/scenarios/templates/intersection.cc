// The "intersection" template: the ego approaches from the south and goes straight or
// turns; crossing traffic on the east and west arms timed to reach the box
// about when the ego does; oncoming traffic from the north.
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
namespace {

/// The turn a connector lane makes: its heading change (rad, + left).
double TurnOf(const LaneNetwork& net, int lane) {
  const LaneCurve& c = net.curve(lane);
  return WrapAngle(c.HeadingAt(c.length_m()) - c.HeadingAt(0.0));
}

/// The successor of `lane` that turns as asked: -1 right, 0 straight, +1
/// left; -1 when there is none.
int ConnectorOf(const LaneNetwork& net, int lane, int turn) {
  for (int next : net.successors(lane)) {
    const double t = TurnOf(net, next);
    const int kind = t > 0.3 ? 1 : (t < -0.3 ? -1 : 0);
    if (kind == turn) return next;
  }
  return -1;
}

}  // namespace

Scenario Intersection(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed) {
  IntersectionOptions io;
  io.lanes = rng.Bernoulli(0.7) ? 1 : 2;
  io.speed_limit_mps = rng.Uniform(11.1, 13.9);
  io.arm_length_m = std::max(150.0, 0.6 * io.speed_limit_mps * o.duration_s + 60.0);
  SceneBuilder b(MakeFourWayIntersection(io), &rng);
  const double limit = io.speed_limit_mps;

  // The ego: straight (1/2), left (1/4) or right (1/4), from a lane that
  // has that turn (left from the leftmost, right from the rightmost).
  const int turn = rng.Bernoulli(0.5) ? 0 : (rng.Bernoulli(0.5) ? 1 : -1);
  const int ego_index =
      turn == 1 ? io.lanes - 1 : (turn == -1 ? 0 : static_cast<int>(rng.Below(io.lanes)));
  const int ego_in = b.Lane(fmt::format("s_in{}", ego_index));
  const int connector = ConnectorOf(b.net(), ego_in, turn);
  HINDSIGHT_CHECK(connector >= 0);
  const double ego_dist = rng.Uniform(25.0, 60.0);  // to the box edge
  const double ego_speed = rng.Uniform(0.6, 0.9) * limit;
  b.PlaceEgo(b.RouteFrom(ego_in, {connector}), b.Length(ego_in) - ego_dist, ego_speed);
  const double ego_arrival_s = ego_dist / ego_speed;

  // Everyone else drives straight with probability 0.7, else turns where
  // the lane allows.
  auto route_from = [&](int in) {
    const int straight = ConnectorOf(b.net(), in, 0);
    if (straight >= 0 && rng.Bernoulli(0.7)) return b.RouteFrom(in, {straight});
    return b.RouteFrom(in);
  };
  // A vehicle timed to reach the box `arrival` s from now, then a stream
  // behind it.
  auto timed_group = [&](const std::string& arm, int count) {
    const int in = b.Lane(fmt::format("{}_in{}", arm, rng.Below(io.lanes)));
    const double speed = rng.Uniform(0.7, 1.0) * limit;
    const double arrival_s = ego_arrival_s + rng.Uniform(-1.5, 2.5);
    const double s = b.Length(in) - std::max(6.0, speed * arrival_s);
    std::vector<int> route = route_from(in);
    const BoxSize car = DrawCar(rng);
    b.AddHuman(std::move(route), 0, s, 0.0, speed, car, "vehicle", Role{});
    double rear = s - 3.0;
    for (int i = 1; i < count && !b.full(); ++i) {
      const BoxSize size = DrawCar(rng);
      const double si = rear - rng.Uniform(10.0, 35.0) - 0.5 * size.length_m;
      std::vector<int> route_i = route_from(in);
      const double speed_i = rng.Uniform(0.7, 1.0) * limit;
      b.AddHuman(std::move(route_i), 0, si, 0.0, speed_i, size, "vehicle", Role{});
      rear = si - 0.5 * size.length_m;
    }
  };
  timed_group("e", DrawInt(rng, 2, 4));
  timed_group("w", DrawInt(rng, 2, 4));
  timed_group("n", DrawInt(rng, 1, 3));
  // The ego's own arm: maybe a leader between it and the box, followers.
  if (ego_dist > 35.0 && rng.Bernoulli(0.5)) {
    std::vector<int> route = route_from(ego_in);
    const double s = b.Length(ego_in) - rng.Uniform(5.0, ego_dist - 20.0);
    const double speed = rng.Uniform(0.5, 0.9) * ego_speed;
    const BoxSize car = DrawCar(rng);
    b.AddHuman(std::move(route), 0, s, 0.0, speed, car, "vehicle", Role{});
  }
  const double ego_s = b.ego_s();
  const int followers = DrawInt(rng, 0, 2);
  double rear = ego_s - 2.5;
  for (int i = 0; i < followers; ++i) {
    const BoxSize size = DrawCar(rng);
    const double s = rear - rng.Uniform(12.0, 30.0) - 0.5 * size.length_m;
    std::vector<int> route = route_from(ego_in);
    const double speed = rng.Uniform(0.8, 1.0) * ego_speed;
    b.AddHuman(std::move(route), 0, s, 0.0, speed, size, "vehicle", Role{});
    rear = s - 0.5 * size.length_m;
  }
  // Background far up the other arms.
  std::vector<std::vector<int>> far;
  for (const char* arm : {"e", "w", "n"}) {
    for (int i = 0; i < io.lanes; ++i) far.push_back({b.Lane(fmt::format("{}_in{}", arm, i))});
  }
  b.TopUpWith([&] {
    const int in = far[rng.Below(far.size())].front();
    std::vector<int> route = route_from(in);
    const double s = b.Length(in) - rng.Uniform(60.0, 140.0);
    const double speed = rng.Uniform(0.7, 1.0) * limit;
    const BoxSize car = DrawCar(rng);
    b.AddHuman(std::move(route), 0, s, 0.0, speed, car, "vehicle", Role{});
  });
  return b.Finish(params_seed, o.behavior);
}

}  // namespace hindsight::scenario_templates
