// Internal to the scenarios module: what every scene template builds with
// (the SceneBuilder, the shared random draws, the carriageways); the
// templates are in templates/, one file each, listed in registry.cc.
// World frame of the map, metres, m/s. Random draws: one per statement or
// braced list, never two in one call's arguments (docs/scenarios.md says why).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "core/types.h"
#include "driving/map/lane_geometry.h"
#include "driving/map/road_map.h"
#include "driving/scenarios/scenarios.h"
#include "driving/traffic/traffic.h"
#include "geometry/box.h"

namespace hindsight::scenario_templates {

inline constexpr int kMinHumans = 6;
inline constexpr int kMaxHumans = 20;
/// Smallest separating-axis gap between any two boxes at t = 0 (m).
inline constexpr double kSpawnClearanceM = 1.0;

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

/// Uniform in [lo, hi].
int DrawInt(Rng& rng, int lo, int hi);
/// A car (one in ten a van): length and width, m.
BoxSize DrawCar(Rng& rng);
/// A truck of length in [min_length_m, max_length_m], 2.5 m wide.
BoxSize DrawTruck(Rng& rng, double min_length_m, double max_length_m);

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
  std::vector<int> RouteFrom(int lane, const std::vector<int>& forced = {});

  State PoseAt(int lane, double s_m, double lateral_m, double speed_mps) const;

  void PlaceEgo(std::vector<int> route, double s_m, double speed_mps);

  /// Adds a human on route[route_pos] at (s, lateral); false (nothing added)
  /// when the scene is full, s is off that lane or the box would come within
  /// kSpawnClearanceM of another. `changing_lane` starts it mid lane change
  /// from its lateral offset back to the lane's centre.
  bool AddHuman(std::vector<int> route, int route_pos, double s_m, double lateral_m,
                double speed_mps, BoxSize size, const std::string& type, const Role& role,
                bool changing_lane = false);

  /// A car on a single-lane route at s, centred, with a drawn size.
  bool AddCar(const std::vector<int>& route, double s_m, double speed_mps, const Role& role = {}) {
    return AddHuman(route, 0, s_m, 0.0, speed_mps, DrawCar(rng_), "vehicle", role);
  }

  /// A stream of up to `count` cars on `route` (first lane) from s_from
  /// forwards: the first at s_from + a gap, each next one a bumper-to-bumper
  /// gap further, until s_to. Returns the indices of the humans added.
  std::vector<int> AddStream(const std::vector<int>& route, double s_from_m, double s_to_m,
                             int count, Range gap_m, Range speed_mps);

  /// Calls `try_add` (which draws one background human and tries to add
  /// it) until the scene has kMinHumans or 200 tries have failed: the
  /// background that keeps every scene populated.
  void TopUpWith(const std::function<void()>& try_add);

  /// Tops the scene up (TopUpWith) with cars at random places of `routes`
  /// (first lanes), s drawn from `s_m`, speed from `speed_mps`.
  void TopUp(const std::vector<std::vector<int>>& routes, Range s_m, Range speed_mps);

  /// Overrides the role of human `i` (e.g. the head of a column).
  void SetRole(int i, const Role& role) { roles_[i] = role; }
  double HumanS(int i) const { return humans_[i].s_m; }

  /// The finished scene: driver parameters drawn from `behavior`, one
  /// sub-stream of `params_seed` per human, then the roles applied (the
  /// caller names it: id, template, seed, timing).
  Scenario Finish(std::uint64_t params_seed, const std::string& behavior);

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
RoadMap DrawCarriageway(Rng& rng, int lanes, double speed_limit_mps, double length_m);

/// Road long enough for `duration_s` at the limit from `start_m`, plus room
/// for the traffic ahead.
double RoadLength(double start_m, double speed_limit_mps, double duration_s);

/// The single-lane routes {"l0"}, {"l1"}, ... of a carriageway of `lanes` lanes.
std::vector<std::vector<int>> SingleLaneRoutes(const SceneBuilder& b, int lanes);

}  // namespace hindsight::scenario_templates
