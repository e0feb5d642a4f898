// Random draws: one draw per statement or braced list: argument evaluation
// order is unspecified (as is the order of the operands of `*`, `+`, ...), so
// `f(rng.Uniform(..), DrawCar(rng))` would build a different scene per
// compiler and break bit-for-bit replay from the seed. Draw into named locals
// first; a braced list is evaluated left to right. A draw is anything that
// advances the Rng (rng.*, Range::Draw, Draw*, RouteFrom, route_from).

#include "driving/scenarios/scenarios.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>

#include "core/error.h"
#include "core/random.h"
#include "driving/map/lane_geometry.h"
#include "driving/map/road_generators.h"
#include "geometry/box.h"

namespace hindsight {
namespace {

constexpr int kMinHumans = 6;
constexpr int kMaxHumans = 20;
/// Smallest separating-axis gap between any two boxes at t = 0 (m).
constexpr double kSpawnClearanceM = 1.0;
/// Random streams of a scene seed: the layout (road, placement, speeds,
/// roles) and the driver parameters (one sub-stream per human; replicates
/// r > 0 one stream of it each, ReplicateParamsSeed). The header documents
/// these values.
constexpr std::uint64_t kLayoutStream = 1;
constexpr std::uint64_t kParamsStream = 2;

constexpr const char* kTemplates[] = {"stopped_truck", "intersection", "parked_cars",
                                      "lane_changes",  "merge",        "stop_and_go"};
constexpr int kNumTemplates = 6;

/// What a template asks of a vehicle beyond its drawn driver parameters.
struct Role {
  bool stopped = false;             ///< parked / broken down: stands still
  double desired_speed_mps = -1.0;  ///< >= 0: replaces the drawn desired speed (a slow leader)
  bool may_change_lanes = true;
};

/// A closed interval to draw from.
struct Range {
  double lo = 0.0, hi = 0.0;
  double Draw(Rng& rng) const { return rng.Uniform(lo, hi); }
};

int DrawInt(Rng& rng, int lo, int hi) {  // uniform in [lo, hi]
  return lo + static_cast<int>(rng.Below(static_cast<std::uint64_t>(hi - lo + 1)));
}

BoxSize DrawCar(Rng& rng) {
  // One in ten is a van.
  if (rng.Bernoulli(0.1)) return {rng.Uniform(5.2, 5.9), rng.Uniform(2.0, 2.1)};
  return {rng.Uniform(4.1, 4.9), rng.Uniform(1.75, 1.95)};
}

BoxSize DrawTruck(Rng& rng, double min_length_m, double max_length_m) {
  return {rng.Uniform(min_length_m, max_length_m), 2.5};
}

/// Builds one scene: the map, the ego and the humans placed one by one, each
/// accepted only when it lies on its lane and clears every box placed so far.
class SceneBuilder {
 public:
  SceneBuilder(RoadMap map, Rng* rng) : map_(std::move(map)), net_(map_), rng_(*rng) {}

  const LaneNetwork& net() const { return net_; }
  Rng& rng() { return rng_; }
  int num_humans() const { return static_cast<int>(humans_.size()); }
  bool full() const { return num_humans() >= kMaxHumans; }
  double ego_s() const { return ego_s_; }
  double ego_speed() const { return ego_.speed_mps; }
  int ego_lane() const { return ego_route_.front(); }

  /// Lane index of `id`; the generators guarantee it exists.
  int Lane(const std::string& id) const {
    const int lane = net_.Find(id);
    HINDSIGHT_CHECK(lane >= 0);
    return lane;
  }
  double Length(int lane) const { return net_.curve(lane).length_m(); }
  double Limit(int lane) const { return net_.speed_limit_mps(lane, 13.9); }

  /// `lane` followed along successors until a lane has none (at most 8
  /// lanes): the i-th step takes forced[i] when given (it must be a
  /// successor), else a successor drawn at random.
  std::vector<int> RouteFrom(int lane, const std::vector<int>& forced = {}) {
    std::vector<int> route{lane};
    for (std::size_t i = 0; route.size() < 8; ++i) {
      const std::vector<int>& next = net_.successors(route.back());
      if (next.empty()) break;
      if (i < forced.size()) {
        route.push_back(forced[i]);
      } else {
        route.push_back(next[rng_.Below(next.size())]);
      }
    }
    return route;
  }

  State PoseAt(int lane, double s_m, double lateral_m, double speed_mps) const {
    const LaneCurve& c = net_.curve(lane);
    const Point2 p = c.PointAt(s_m, lateral_m);
    return State{p.x_m, p.y_m, c.HeadingAt(s_m), speed_mps};
  }

  void PlaceEgo(std::vector<int> route, double s_m, double speed_mps) {
    HINDSIGHT_CHECK(!route.empty() && s_m >= 0 && s_m <= Length(route.front()));
    ego_route_ = std::move(route);
    ego_s_ = s_m;
    ego_ = PoseAt(ego_route_.front(), s_m, 0.0, speed_mps);
    boxes_.push_back(OrientedBox::FromState(ego_, ego_size_));
  }

  /// Adds a human on route[route_pos] at (s, lateral); false (nothing added)
  /// when the scene is full, s is off that lane or the box would come within
  /// kSpawnClearanceM of another. `lane_change_from_m` != 0 starts it mid
  /// lane change from that offset (its lateral_m).
  bool AddHuman(std::vector<int> route, int route_pos, double s_m, double lateral_m,
                double speed_mps, BoxSize size, const std::string& type, const Role& role,
                bool changing_lane = false) {
    if (full()) return false;
    const int lane = route[route_pos];
    if (!(s_m >= 0.5 * size.length_m && s_m <= Length(lane) - 0.5 * size.length_m)) return false;
    const State pose = PoseAt(lane, s_m, lateral_m, speed_mps);
    const OrientedBox box = OrientedBox::FromState(pose, size);
    for (const OrientedBox& other : boxes_) {
      if (SeparatingAxisGap(box, other) < kSpawnClearanceM) return false;
    }
    Vehicle v;
    v.id = fmt::format("h{:02d}", num_humans());
    v.type = type;
    v.size = size;
    v.route = std::move(route);
    v.route_pos = route_pos;
    v.s_m = s_m;
    v.lateral_m = lateral_m;
    v.speed_mps = std::max(0.0, speed_mps);
    if (changing_lane) {
      v.lane_change_elapsed_s = 0.0;
      v.lane_change_from_m = lateral_m;
    }
    humans_.push_back(std::move(v));
    roles_.push_back(role);
    boxes_.push_back(box);
    return true;
  }

  /// A car on a single-lane route at s, centred, with a drawn size.
  bool AddCar(const std::vector<int>& route, double s_m, double speed_mps, const Role& role = {}) {
    return AddHuman(route, 0, s_m, 0.0, speed_mps, DrawCar(rng_), "vehicle", role);
  }

  /// A stream of up to `count` cars on `route` (first lane) from s_from
  /// forwards: the first at s_from + a gap, each next one a bumper-to-bumper
  /// gap further, until s_to. Returns the indices of the humans added.
  std::vector<int> AddStream(const std::vector<int>& route, double s_from_m, double s_to_m,
                             int count, Range gap_m, Range speed_mps) {
    std::vector<int> added;
    double rear_m = s_from_m;  // front bumper of the previous vehicle
    for (int i = 0; i < count && !full(); ++i) {
      const BoxSize size = DrawCar(rng_);
      const double s = rear_m + gap_m.Draw(rng_) + 0.5 * size.length_m;
      if (s > s_to_m) break;
      const double speed = speed_mps.Draw(rng_);
      if (AddHuman(route, 0, s, 0.0, speed, size, "vehicle", Role{})) {
        added.push_back(num_humans() - 1);
      }
      rear_m = s + 0.5 * size.length_m;
    }
    return added;
  }

  /// Calls `try_add` (which draws one background human and tries to add
  /// it) until the scene has kMinHumans or 200 tries have failed: the
  /// background that keeps every scene populated.
  void TopUpWith(const std::function<void()>& try_add) {
    for (int tries = 0; tries < 200 && num_humans() < kMinHumans; ++tries) try_add();
  }

  /// Tops the scene up (TopUpWith) with cars at random places of `routes`
  /// (first lanes), s drawn from `s_m`, speed from `speed_mps`.
  void TopUp(const std::vector<std::vector<int>>& routes, Range s_m, Range speed_mps) {
    TopUpWith([&] {
      const std::vector<int>& route = routes[rng_.Below(routes.size())];
      const double s = s_m.Draw(rng_);
      const double speed = speed_mps.Draw(rng_);
      AddCar(route, s, speed);
    });
  }

  /// Overrides the role of human `i` (e.g. the head of a column).
  void SetRole(int i, const Role& role) { roles_[i] = role; }
  double HumanS(int i) const { return humans_[i].s_m; }

  /// The finished scene: driver parameters drawn from `behavior`, one
  /// sub-stream of `params_seed` per human, then the roles applied.
  Scenario Finish(const std::string& template_name, std::uint64_t params_seed,
                  const std::string& behavior) {
    HINDSIGHT_CHECK(num_humans() >= kMinHumans && num_humans() <= kMaxHumans);
    const BehaviorDistribution distribution = BehaviorDistribution::Named(behavior);
    for (int i = 0; i < num_humans(); ++i) {
      Vehicle& v = humans_[i];
      Rng rng(DeriveSeed(params_seed, static_cast<std::uint64_t>(i)));
      v.params = distribution.Sample(rng, Limit(v.lane()));
      const Role& role = roles_[i];
      if (role.stopped) {
        v.params.stopped = true;
        v.params.may_change_lanes = false;
      }
      if (role.desired_speed_mps >= 0) v.params.idm.desired_speed_mps = role.desired_speed_mps;
      if (!role.may_change_lanes) v.params.may_change_lanes = false;
    }
    Scenario s;
    s.template_name = template_name;
    s.map = std::move(map_);
    s.ego_start = ego_;
    s.ego_size = ego_size_;
    s.ego_route = std::move(ego_route_);
    s.ego_speed_limit_mps = net_.speed_limit_mps(s.ego_route.front(), 13.9);
    s.humans = std::move(humans_);
    s.behavior = behavior;
    return s;
  }

 private:
  RoadMap map_;
  LaneNetwork net_;
  Rng& rng_;
  BoxSize ego_size_{4.5, 1.9};
  State ego_;
  double ego_s_ = 0.0;
  std::vector<int> ego_route_;
  std::vector<Vehicle> humans_;
  std::vector<Role> roles_;
  std::vector<OrientedBox> boxes_;  ///< the ego's, then every human's
};

/// A one-way carriageway of `lanes` lanes ("l0" rightmost) at least
/// `length_m` long: straight, or (with probability 0.3) a straight lead-in,
/// an arc of radius 150..350 m turning 0.4..1.0 rad either way and a
/// straight lead-out.
RoadMap DrawCarriageway(Rng& rng, int lanes, double speed_limit_mps, double length_m) {
  if (rng.Bernoulli(0.3)) {
    CurvedRoadOptions o;
    o.lanes = lanes;
    o.lead_in_m = rng.Uniform(80.0, 200.0);
    o.radius_m = rng.Uniform(150.0, 350.0);
    const double sign = rng.Bernoulli(0.5) ? 1.0 : -1.0;
    o.arc_rad = sign * rng.Uniform(0.4, 1.0);
    o.lead_out_m = std::max(60.0, length_m - o.lead_in_m - o.radius_m * std::abs(o.arc_rad));
    o.speed_limit_mps = speed_limit_mps;
    o.prefix = "l";
    return MakeCurvedRoad(o);
  }
  StraightRoadOptions o;
  o.lanes = lanes;
  o.length_m = length_m;
  o.speed_limit_mps = speed_limit_mps;
  o.prefix = "l";
  return MakeStraightRoad(o);
}

/// Road long enough for `duration_s` at the limit from `start_m`, plus room
/// for the traffic ahead.
double RoadLength(double start_m, double speed_limit_mps, double duration_s) {
  return start_m + 1.1 * speed_limit_mps * duration_s + 250.0;
}

std::vector<std::vector<int>> SingleLaneRoutes(const SceneBuilder& b, int lanes) {
  std::vector<std::vector<int>> routes;
  for (int i = 0; i < lanes; ++i) routes.push_back({b.Lane(fmt::format("l{}", i))});
  return routes;
}

// -- stopped_truck: a truck 10-12 m long stopped in the ego lane 60-120 m
// ahead; a stream with gaps in the lane to its left; background elsewhere.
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
  return b.Finish("stopped_truck", params_seed, o.behavior);
}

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

// -- intersection: the ego approaches from the south and goes straight or
// turns; crossing traffic on the east and west arms timed to reach the box
// about when the ego does; oncoming traffic from the north.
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
  return b.Finish("intersection", params_seed, o.behavior);
}

// -- parked_cars: 3-7 stopped cars along the curb of lane 0; the ego in the
// curb lane (it must go around them) or beside it; moving traffic beside.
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
  return b.Finish("parked_cars", params_seed, o.behavior);
}

// -- lane_changes: the ego in the middle of three lanes; in each neighbour
// lane a slow vehicle ahead with faster cars close behind it (MOBIL moves
// them into the ego lane, which is freer); in half the scenes one car is
// already changing into the ego lane just ahead of it.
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
  return b.Finish("lane_changes", params_seed, o.behavior);
}

// -- merge: the ego on the rightmost main lane reaching the acceleration
// lane in 2-7 s; ramp vehicles timed to arrive about then; main traffic
// ahead, behind and in the lane(s) to the left.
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
  return b.Finish("merge", params_seed, o.behavior);
}

// -- stop_and_go: dense traffic in the ego lane and a neighbour: queues of
// stopped cars (small gaps) alternating with moving platoons, headed by a
// slow leader, so the ego stops, goes and stops again as the queues
// discharge and compress. (The traffic model has no scripted braking; the
// waves come from these initial conditions.)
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
  return b.Finish("stop_and_go", params_seed, o.behavior);
}

using TemplateFn = Scenario (*)(Rng&, const SuiteOptions&, std::uint64_t);
constexpr TemplateFn kTemplateFns[kNumTemplates] = {&StoppedTruck, &Intersection, &ParkedCars,
                                                    &LaneChanges,  &Merge,        &StopAndGo};

int TemplateIndex(const std::string& name) {
  for (int i = 0; i < kNumTemplates; ++i) {
    if (name == kTemplates[i]) return i;
  }
  return -1;
}

void ThrowIfInvalid(const SuiteOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("scenario options: {}", why);
}

Scenario Build(int template_index, std::string id, std::uint64_t scene_seed,
               const SuiteOptions& options) {
  Rng layout(DeriveSeed(scene_seed, kLayoutStream));
  Scenario s = kTemplateFns[template_index](layout, options,
                                            ReplicateParamsSeed(scene_seed, options.replicate));
  s.id = std::move(id);
  s.seed = scene_seed;
  s.duration_s = options.duration_s;
  s.dt_s = options.dt_s;
  s.replicate = options.replicate;
  return s;
}

}  // namespace

std::string SuiteOptions::Validate() const {
  const std::vector<std::string> suites = SuiteNames();
  if (std::find(suites.begin(), suites.end(), suite) == suites.end())
    return fmt::format("suite = \"{}\": unknown (known: {})", suite, fmt::join(suites, ", "));
  if (scenes < 1) return fmt::format("scenes = {}: must be >= 1", scenes);
  const std::vector<std::string> behaviors = BehaviorDistribution::Names();
  if (std::find(behaviors.begin(), behaviors.end(), behavior) == behaviors.end())
    return fmt::format("behavior = \"{}\": unknown (known: {})", behavior,
                       fmt::join(behaviors, ", "));
  if (!(std::isfinite(dt_s) && dt_s > 0))
    return fmt::format("dt_s = {}: must be finite and > 0", dt_s);
  if (!(std::isfinite(duration_s) && duration_s >= dt_s))
    return fmt::format("duration_s = {}: must be finite and >= dt_s = {}", duration_s, dt_s);
  if (replicate < 0) return fmt::format("replicate = {}: must be >= 0", replicate);
  return {};
}

std::uint64_t ReplicateParamsSeed(std::uint64_t scene_seed, int replicate) {
  if (replicate < 0) ThrowInvalid("replicate = {}: must be >= 0", replicate);
  const std::uint64_t params_seed = DeriveSeed(scene_seed, kParamsStream);
  if (replicate == 0) return params_seed;
  return DeriveSeed(params_seed, kReplicateStream + static_cast<std::uint64_t>(replicate));
}

std::vector<std::string> TemplateNames() {
  return std::vector<std::string>(std::begin(kTemplates), std::end(kTemplates));
}

std::vector<std::string> SuiteNames() {
  std::vector<std::string> names{"default"};
  for (const char* t : kTemplates) names.emplace_back(t);
  return names;
}

std::string SuiteTemplate(const std::string& suite, int index) {
  if (index < 0) ThrowInvalid("scene index {}: must be >= 0", index);
  if (suite == "default") return kTemplates[index % kNumTemplates];
  if (TemplateIndex(suite) < 0)
    ThrowInvalid("suite = \"{}\": unknown (known: {})", suite, fmt::join(SuiteNames(), ", "));
  return suite;
}

std::string ScenarioId(const std::string& template_name, int index) {
  return fmt::format("{}-{:04d}", template_name, index);
}

Scenario MakeScenario(const SuiteOptions& options, int index) {
  ThrowIfInvalid(options);
  if (index < 0 || index >= options.scenes)
    ThrowInvalid("scene index {}: must be in [0, scenes = {})", index, options.scenes);
  const int t = TemplateIndex(SuiteTemplate(options.suite, index));
  return Build(t, ScenarioId(kTemplates[t], index),
               DeriveSeed(options.seed, static_cast<std::uint64_t>(index)), options);
}

Scenario MakeScenarioFromSeed(const std::string& id, std::uint64_t scene_seed,
                              const SuiteOptions& options) {
  ThrowIfInvalid(options);
  const std::size_t dash = id.rfind('-');
  const std::string name = dash == std::string::npos ? id : id.substr(0, dash);
  const std::string digits = dash == std::string::npos ? "" : id.substr(dash + 1);
  const int t = TemplateIndex(name);
  const bool numeric = !digits.empty() && std::all_of(digits.begin(), digits.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
  if (t < 0 || !numeric)
    ThrowInvalid("scene id \"{}\": expected \"<template>-<index>\" with a template of {}", id,
                 fmt::join(TemplateNames(), ", "));
  return Build(t, id, scene_seed, options);
}

std::vector<Scenario> MakeSuite(const SuiteOptions& options) {
  ThrowIfInvalid(options);
  std::vector<Scenario> scenes;
  scenes.reserve(static_cast<std::size_t>(options.scenes));
  for (int i = 0; i < options.scenes; ++i) scenes.push_back(MakeScenario(options, i));
  return scenes;
}

}  // namespace hindsight
