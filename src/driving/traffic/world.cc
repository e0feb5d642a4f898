// TrafficWorld: the step of the traffic model (rules: traffic.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "core/error.h"
#include "driving/traffic/topology.h"
#include "driving/traffic/traffic.h"

namespace hindsight {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;
constexpr double kCrossingMin_rad = kPi / 4;  // crossing users: 45°..135° to the path
constexpr double kCrossingMax_rad = 3 * kPi / 4;
constexpr double kParallel_rad = kPi / 6;       // a lane-change target runs within 30°
constexpr double kMinChangeGap_m = 1.0;         // bumper gap a lane change needs both sides
constexpr double kMaxLaneChangeYaw_rad = 0.35;  // the largest lane-change yaw (20°)
constexpr double kMinPostEncroachment_s = 1.0;  // gap acceptance margin after clearing
constexpr double kClearMargin_m = 1.0;          // beyond half the other lane's width
constexpr double kStoppedSpeed_mps = 0.5;       // slower counts as standing
constexpr double kEgoAccel_mps2 = 2.0;          // the ego's assumed start inside a conflict lane
constexpr double kEgoMaxSpeed_mps = 10.0;
constexpr double kConflictHorizon_s = 10.0;     // paths reach at least v * this for conflicts
constexpr double kCrossingClearMargin_s = 0.5;  // a crossing user must be out this early
constexpr double kStopBeforeLine_m = 1.0;       // where a yielding driver's front stops
constexpr double kCommitMargin_m = 2.0;         // commit zone beyond the stopping distance
constexpr double kFromPosesLaneChange_m = 0.3;  // FromPoses: offsets that count as a change
constexpr double kFromPosesMoving_mps = 1.0;
constexpr double kFromPosesRouteExtra_m = 200.0;
constexpr double kMobilPhase = 0.6180339887498949;
constexpr double kLaneChangeRouteExtra_m = 200.0;

// Earliest time (s) to cover d_m starting at v_mps, accelerating at a_mps2 up
// to vmax_mps (then cruising); 0 for d <= 0, inf when it never gets there.
double EarliestArrival(double d_m, double v_mps, double a_mps2, double vmax_mps) {
  if (d_m <= 0) return 0.0;
  const double v = std::max(0.0, v_mps);
  if (a_mps2 <= 0 || v >= vmax_mps) return v > 1e-9 ? d_m / v : kInf;
  const double t_acc = (vmax_mps - v) / a_mps2;
  const double d_acc = v * t_acc + 0.5 * a_mps2 * t_acc * t_acc;
  if (d_m <= d_acc) return (std::sqrt(v * v + 2.0 * a_mps2 * d_m) - v) / a_mps2;
  return t_acc + (d_m - d_acc) / vmax_mps;
}

// Quintic smoothstep q(u) = 10u³ − 15u⁴ + 6u⁵ and its derivative.
double Smoothstep5(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double Smoothstep5Rate(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }

// Lateral offset and its rate (m/s) of vehicle v's lane change.
std::pair<double, double> LaneChangeLateral(const Vehicle& v) {
  if (v.lane_change_elapsed_s < 0) return {v.lateral_m, 0.0};
  const double duration = v.params.lane_change_duration_s;
  const double u = std::min(1.0, v.lane_change_elapsed_s / duration);
  return {v.lane_change_from_m * (1.0 - Smoothstep5(u)),
          -v.lane_change_from_m * Smoothstep5Rate(u) / duration};
}

// The yaw (rad) of a lane change relative to the lane: atan2(dlateral/dt,
// max(v, 1 m/s)), at most kMaxLaneChangeYaw_rad either way.
double LaneChangeYaw(const Vehicle& v) {
  const double rate = LaneChangeLateral(v).second;
  if (rate == 0.0) return 0.0;
  return std::clamp(std::atan2(rate, std::max(v.speed_mps, 1.0)), -kMaxLaneChangeYaw_rad,
                    kMaxLaneChangeYaw_rad);
}

bool IsCrossing(double rel_heading_rad) {
  const double a = std::abs(rel_heading_rad);
  return a > kCrossingMin_rad && a < kCrossingMax_rad;
}

}  // namespace

// ---------------------------------------------------------------------------
// Per-step working state.

struct TrafficWorld::Scratch {
  // A road user as the rules see it this step; vehicles 0..n-1, the ego n.
  struct User {
    double x = 0, y = 0, heading = 0, speed = 0, hl = 0, hw = 0;
    int lane = -1;          // vehicles: current lane; the ego: -1 (always projected)
    double s = 0, lat = 0;  // on `lane`
    double yaw = 0;         // heading relative to `lane` (a lane change)
    bool changing = false;  // a lane change into `lane` is in progress
    bool stopped = false;
    bool active = false;  // the ego: present
  };
  // One lane of a path: path coordinate sigma = sigma0 + s for s in [s_lo, s_hi].
  struct Piece {
    int lane = -1;
    double sigma0 = 0, s_lo = 0, s_hi = 0;
  };
  struct Key {
    int group = 0;
    double t = 0;
    int index = 0;
    bool operator<(const Key& o) const {
      if (group != o.group) return group < o.group;
      if (t != o.t) return t < o.t;
      return index < o.index;
    }
  };
  struct Leader {
    double gap = kInf, speed = 0, sigma = 0, along = 0;
    int user = -1;
  };
  struct Crossing {
    int vehicle, user;
    double gap, sigma, along;
  };

  std::vector<User> users;
  std::vector<Piece> pieces;      // every vehicle's path, flat
  std::vector<int> piece_begin;   // [n + 1]
  std::vector<Piece> prev_piece;  // [n]: the lane before the current one (lane -1: none)
  std::vector<Piece> ego_tree;    // the lanes the ego may drive into, with sigma0
  std::vector<Piece> tmp_pieces;  // a lane-change candidate's path
  double ego_s = 0;
  std::vector<Key> keys;
  std::vector<Leader> leaders;  // aligned leaders
  std::vector<Crossing> crossings;
  std::vector<double> end_gap;      // gap to a lane end on the path
  std::vector<double> accel_mobil;  // car-following + lane ends (MOBIL's "now")
  std::vector<double> accel;        // what is applied (also give-way holds)
  std::vector<int> give_way_piece;  // index into the vehicle's pieces, -1 none
  std::vector<char> inside;
  // Projection cache: [user * lanes + lane], valid when stamp matches.
  std::vector<LaneCurve::Frenet> proj;
  std::vector<std::uint32_t> proj_stamp;
  std::uint32_t stamp = 0;
};

TrafficWorld::ScratchHolder::ScratchHolder() : p(std::make_unique<Scratch>()) {}
TrafficWorld::ScratchHolder::ScratchHolder(const ScratchHolder&) : p(std::make_unique<Scratch>()) {}
TrafficWorld::ScratchHolder& TrafficWorld::ScratchHolder::operator=(const ScratchHolder&) {
  return *this;  // scratch content is never copied
}
TrafficWorld::ScratchHolder::ScratchHolder(ScratchHolder&&) noexcept = default;
TrafficWorld::ScratchHolder& TrafficWorld::ScratchHolder::operator=(ScratchHolder&&) noexcept =
    default;
TrafficWorld::ScratchHolder::~ScratchHolder() = default;

// ---------------------------------------------------------------------------
// Construction.

TrafficWorld::TrafficWorld(const LaneNetwork* network, std::vector<Vehicle> vehicles,
                           const TrafficOptions& options)
    : network_(network), vehicles_(std::move(vehicles)), options_(options) {
  if (network_ == nullptr) ThrowInvalid("traffic world: network is null");
  if (std::string e = options_.Validate(); !e.empty()) ThrowInvalid("traffic options: {}", e);
  const int lanes = network_->num_lanes();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    const std::string who = fmt::format("traffic vehicle {} (\"{}\")", i, v.id);
    if (v.route.empty()) ThrowInvalid("{}: route is empty", who);
    for (std::size_t k = 0; k < v.route.size(); ++k) {
      if (v.route[k] < 0 || v.route[k] >= lanes)
        ThrowInvalid("{}: route[{}] = {}: not a lane index (the map has {} lanes)", who, k,
                     v.route[k], lanes);
      if (k > 0) {
        const auto& succ = network_->successors(v.route[k - 1]);
        if (std::find(succ.begin(), succ.end(), v.route[k]) == succ.end())
          ThrowInvalid("{}: route[{}] = \"{}\" is not a successor of route[{}] = \"{}\"", who, k,
                       network_->id(v.route[k]), k - 1, network_->id(v.route[k - 1]));
      }
    }
    if (v.route_pos < 0 || v.route_pos >= static_cast<int>(v.route.size()))
      ThrowInvalid("{}: route_pos = {}: must be in [0, {})", who, v.route_pos, v.route.size());
    if (!std::isfinite(v.s_m)) ThrowInvalid("{}: s_m = {}: must be finite", who, v.s_m);
    if (!std::isfinite(v.lateral_m))
      ThrowInvalid("{}: lateral_m = {}: must be finite", who, v.lateral_m);
    if (!(std::isfinite(v.speed_mps) && v.speed_mps >= 0))
      ThrowInvalid("{}: speed_mps = {}: must be finite and >= 0", who, v.speed_mps);
    if (!(std::isfinite(v.size.length_m) && v.size.length_m > 0 && std::isfinite(v.size.width_m) &&
          v.size.width_m > 0))
      ThrowInvalid("{}: size = {} x {} m: both must be finite and > 0", who, v.size.length_m,
                   v.size.width_m);
    if (std::string e = v.params.Validate(); !e.empty()) ThrowInvalid("{}: params.{}", who, e);
    if (!std::isfinite(v.lane_change_elapsed_s) || !std::isfinite(v.lane_change_from_m) ||
        !std::isfinite(v.hesitation_left_s))
      ThrowInvalid("{}: lane change / hesitation state must be finite", who);
    if (v.committed_lane < -1 || v.committed_lane >= lanes)
      ThrowInvalid("{}: committed_lane = {}: must be -1 or a lane index", who, v.committed_lane);
    if (v.params.stopped) v.speed_mps = 0.0;
    // s past the end of a lane that the route continues from: onto the next.
    while (v.route_pos + 1 < static_cast<int>(v.route.size()) &&
           v.s_m > network_->curve(v.lane()).length_m()) {
      v.s_m -= network_->curve(v.lane()).length_m();
      ++v.route_pos;
    }
    while (v.route_pos > 0 && v.s_m < 0) {
      --v.route_pos;
      v.s_m += network_->curve(v.lane()).length_m();
    }
  }
  topology_ = std::make_shared<const Topology>(*network_);
}

const std::vector<ConflictPoint>& TrafficWorld::conflicts(int lane) const {
  HINDSIGHT_CHECK(lane >= 0 && lane < network_->num_lanes());
  return topology_->conflicts[lane];
}

bool TrafficWorld::LaneEnds(int lane) const {
  HINDSIGHT_CHECK(lane >= 0 && lane < network_->num_lanes());
  return topology_->ends[lane] != 0;
}

State TrafficWorld::Pose(int i) const {
  HINDSIGHT_CHECK(i >= 0 && i < static_cast<int>(vehicles_.size()));
  const Vehicle& v = vehicles_[i];
  const LaneCurve& c = network_->curve(v.lane());
  const Point2 p = c.PointAt(v.s_m, v.lateral_m);
  return {p.x_m, p.y_m, WrapAngle(c.HeadingAt(v.s_m) + LaneChangeYaw(v)), v.speed_mps};
}

// ---------------------------------------------------------------------------
// The step.

// The rules of one step over one world's state (a helper with access to
// TrafficWorld's private types; see traffic.h for the rules it implements).
class TrafficStep {
 public:
  using User = TrafficWorld::Scratch::User;
  using Piece = TrafficWorld::Scratch::Piece;
  using Leader = TrafficWorld::Scratch::Leader;

  TrafficStep(const LaneNetwork& net, const TrafficWorld::Topology& topo, const TrafficOptions& opt,
              std::vector<Vehicle>& vehicles, std::vector<DriverStatus>& status,
              TrafficWorld::Scratch& sc)
      : net_(net),
        topo_(topo),
        opt_(opt),
        veh_(vehicles),
        status_(status),
        sc_(sc),
        n_(static_cast<int>(vehicles.size())),
        ego_(n_) {}

  void Run(const EgoView& ego, double dt_s, double time_s) {
    Prepare(ego);
    for (int i = 0; i < n_; ++i) BuildPath(i);
    BuildEgoTree();
    for (int i = 0; i < n_; ++i) FindGiveWay(i);
    for (int i = 0; i < n_; ++i) FindLeaders(i);
    InheritQueueKeys();
    ResolveCrossings();
    for (int i = 0; i < n_; ++i) GapAcceptance(i, dt_s);
    for (int i = 0; i < n_; ++i)
      if (MobilTicks(i, dt_s, time_s)) ConsiderLaneChange(i);
    for (int i = 0; i < n_; ++i) Move(i, dt_s);
  }

 private:
  // --- users and paths ----------------------------------------------------

  void Prepare(const EgoView& ego) {
    sc_.users.assign(n_ + 1, User{});
    for (int i = 0; i < n_; ++i) {
      const Vehicle& v = veh_[i];
      const LaneCurve& c = net_.curve(v.lane());
      const Point2 p = c.PointAt(v.s_m, v.lateral_m);
      User& u = sc_.users[i];
      u.x = p.x_m, u.y = p.y_m;
      u.yaw = LaneChangeYaw(v);
      u.heading = c.HeadingAt(v.s_m) + u.yaw;
      u.speed = v.speed_mps;
      u.hl = 0.5 * v.size.length_m, u.hw = 0.5 * v.size.width_m;
      u.lane = v.lane(), u.s = v.s_m, u.lat = v.lateral_m;
      u.changing = v.lane_change_elapsed_s >= 0;
      u.stopped = v.params.stopped;
      u.active = true;
    }
    User& e = sc_.users[ego_];
    e.active = ego.present;
    e.x = ego.state.x_m, e.y = ego.state.y_m, e.heading = ego.state.heading_rad;
    e.speed = std::max(0.0, ego.state.speed_mps);
    e.hl = 0.5 * ego.size.length_m, e.hw = 0.5 * ego.size.width_m;

    const std::size_t cache = static_cast<std::size_t>(n_ + 1) * net_.num_lanes();
    if (sc_.proj.size() != cache) {
      sc_.proj.assign(cache, {});
      sc_.proj_stamp.assign(cache, 0);
      sc_.stamp = 0;
    }
    if (++sc_.stamp == 0) {  // wrapped: invalidate everything
      std::fill(sc_.proj_stamp.begin(), sc_.proj_stamp.end(), 0);
      sc_.stamp = 1;
    }
    sc_.pieces.clear();
    sc_.piece_begin.assign(n_ + 1, 0);
    sc_.prev_piece.assign(n_, Piece{});
    sc_.keys.assign(n_, {});
    sc_.leaders.assign(n_, Leader{});
    sc_.crossings.clear();
    sc_.end_gap.assign(n_, kInf);
    sc_.accel_mobil.assign(n_, 0.0);
    sc_.accel.assign(n_, 0.0);
    sc_.give_way_piece.assign(n_, -1);
    sc_.inside.assign(n_, 0);
    status_.assign(n_, DriverStatus{});
  }

  // How far a path reaches: the lookahead, and for conflicts v * 10 s.
  double Reach(double speed) const {
    return std::max(opt_.lookahead_m, speed * kConflictHorizon_s);
  }

  // Appends the path of a driver on route[pos..] at arc length s to `out`.
  void AppendPath(const std::vector<int>& route, int pos, double s, double speed,
                  std::vector<Piece>* out) const {
    const double horizon = s + Reach(speed);
    double sigma0 = 0.0;
    for (int k = pos; k < static_cast<int>(route.size()); ++k) {
      const int lane = route[k];
      const bool last = k + 1 == static_cast<int>(route.size());
      out->push_back({lane, sigma0, k == pos ? -kInf : 0.0, last ? kInf : topo_.length_m[lane]});
      sigma0 += topo_.length_m[lane];
      if (sigma0 >= horizon) break;
    }
  }

  void BuildPath(int i) {
    const Vehicle& v = veh_[i];
    sc_.piece_begin[i] = static_cast<int>(sc_.pieces.size());
    AppendPath(v.route, v.route_pos, v.s_m, v.speed_mps, &sc_.pieces);
    sc_.piece_begin[i + 1] = static_cast<int>(sc_.pieces.size());
    if (v.route_pos > 0) {
      const int prev = v.route[v.route_pos - 1];
      sc_.prev_piece[i] = {prev, -topo_.length_m[prev], 0.0, topo_.length_m[prev]};
    }
  }

  // The ego's lane and the lanes it may drive into (every successor branch),
  // for gap acceptance only.
  void BuildEgoTree() {
    sc_.ego_tree.clear();
    const User& e = sc_.users[ego_];
    if (!topo_.any_conflicts || !e.active) return;
    const int lane = net_.LaneOf(State{e.x, e.y, e.heading, e.speed});
    if (lane < 0) return;
    sc_.ego_s = Project(ego_, lane).s_m;
    const double horizon = sc_.ego_s + Reach(e.speed);
    sc_.ego_tree.push_back({lane, 0.0, -kInf, kInf});
    for (std::size_t k = 0; k < sc_.ego_tree.size(); ++k) {
      const Piece p = sc_.ego_tree[k];
      const double next0 = p.sigma0 + topo_.length_m[p.lane];
      if (next0 >= horizon) continue;
      for (int s : net_.successors(p.lane)) {
        bool seen = false;
        for (const Piece& q : sc_.ego_tree) seen = seen || q.lane == s;
        if (!seen) sc_.ego_tree.push_back({s, next0, 0.0, kInf});
      }
    }
  }

  const LaneCurve::Frenet& Project(int user, int lane) {
    const std::size_t k = static_cast<std::size_t>(user) * net_.num_lanes() + lane;
    if (sc_.proj_stamp[k] != sc_.stamp) {
      const User& u = sc_.users[user];
      sc_.proj[k] = net_.curve(lane).Project({u.x, u.y});
      sc_.proj_stamp[k] = sc_.stamp;
    }
    return sc_.proj[k];
  }

  // A user in the coordinates of `lane`: (s, lateral, heading relative to
  // the lane). False when it is too far from the lane's centreline polyline
  // to matter (only checked when `within_ends`: the caller wants s within
  // the lane, not on its extensions). A vehicle changing into the lane
  // counts as at its centre (its new followers react at once, as in MOBIL).
  struct LaneCoords {
    double s, lat, rel;
  };
  bool CoordsOn(int user, int lane, bool within_ends, LaneCoords* out) {
    const User& u = sc_.users[user];
    if (u.lane == lane) {
      *out = {u.s, u.changing ? 0.0 : u.lat, u.changing ? 0.0 : u.yaw};
      return true;
    }
    const double margin = 0.5 * net_.width_m(lane) + u.hl + u.hw + 1.0;
    if (within_ends && !topo_.box[lane].Near({u.x, u.y}, margin)) return false;
    const LaneCurve::Frenet& f = Project(user, lane);
    *out = {f.s_m, f.lateral_m, WrapAngle(u.heading - net_.curve(lane).SegmentHeading(f.segment))};
    return true;
  }

  static double Along(const User& u, double rel) {
    return u.hl * std::abs(std::cos(rel)) + u.hw * std::abs(std::sin(rel));
  }
  static double Across(const User& u, double rel) {
    return u.hl * std::abs(std::sin(rel)) + u.hw * std::abs(std::cos(rel));
  }

  // Where `user` lies on a path ahead of a driver at path coordinate s_self
  // with lateral offset lat_self; false when it is not in the path within
  // `horizon` (see "Path occupancy" in traffic.h).
  struct Hit {
    double sigma, rel;
    double lat, across, lo, hi;  // its lateral offset and half extent, the corridor
  };
  bool LocateAhead(const Piece* pieces, int num_pieces, double s_self, double lat_self,
                   double horizon, int user, Hit* hit) {
    const User& u = sc_.users[user];
    for (int k = 0; k < num_pieces; ++k) {
      const Piece& p = pieces[k];
      LaneCoords c;
      const bool within_ends = std::isfinite(p.s_lo) && std::isfinite(p.s_hi);
      if (!CoordsOn(user, p.lane, within_ends, &c)) continue;
      if (c.s < p.s_lo || c.s > p.s_hi) continue;
      const double sigma = p.sigma0 + c.s;
      if (sigma <= s_self || sigma - s_self > horizon) continue;
      const double half_w = 0.5 * net_.width_m(p.lane);
      const double lo = std::min(lat_self, 0.0) - half_w, hi = std::max(lat_self, 0.0) + half_w;
      const double across = Across(u, c.rel);
      if (c.lat + across <= lo || c.lat - across >= hi) continue;
      *hit = {sigma, c.rel, c.lat, across, lo, hi};
      return true;
    }
    return false;
  }

  // Whether a crossing user leaves the corridor (at its speed) 0.5 s before
  // driver i could reach it (accelerating as hard as it would).
  bool ClearsBeforeArrival(int i, const Hit& hit, const User& u, double gap) const {
    const double v_lat = u.speed * std::sin(hit.rel);
    if (std::abs(v_lat) < kStoppedSpeed_mps) return false;
    const double exit =
        v_lat > 0 ? hit.hi - (hit.lat - hit.across) : (hit.lat + hit.across) - hit.lo;
    const IdmParams& p = veh_[i].params.idm;
    const double t_me =
        EarliestArrival(gap, veh_[i].speed_mps, p.max_accel_mps2, p.desired_speed_mps);
    return exit / std::abs(v_lat) + kCrossingClearMargin_s < t_me;
  }

  bool Considers(int i, int user) const {
    if (user == i) return false;
    const User& u = sc_.users[user];
    if (!u.active) return false;
    return user != ego_ || veh_[i].params.reacts_to_ego;
  }

  // Whether driver i considers `user` and that user's centre is within the
  // lookahead (plus i's half length and a 20 m margin) of i's centre: the
  // cheap pre-filter of the leader and follower searches.
  bool ConsidersNearby(int i, int user) const {
    if (!Considers(i, user)) return false;
    const User& me = sc_.users[i];
    const User& u = sc_.users[user];
    const double reach = opt_.lookahead_m + me.hl + 20.0;
    const double dx = u.x - me.x, dy = u.y - me.y;
    return dx * dx + dy * dy <= reach * reach;
  }

  // The nearest car-following leader of a driver (vehicle i's body) on a
  // path; crossing users are appended to `crossings` when not null, else
  // count as leaders at speed 0.
  Leader NearestLeader(int i, const Piece* pieces, int num_pieces, double s_self, double lat_self,
                       std::vector<TrafficWorld::Scratch::Crossing>* crossings) {
    const User& me = sc_.users[i];
    Leader best;
    for (int j = 0; j <= n_; ++j) {
      if (!ConsidersNearby(i, j)) continue;
      const User& u = sc_.users[j];
      Hit hit;
      if (!LocateAhead(pieces, num_pieces, s_self, lat_self, opt_.lookahead_m, j, &hit)) continue;
      const double along = Along(u, hit.rel);
      const double gap = hit.sigma - s_self - me.hl - along;
      if (IsCrossing(hit.rel)) {
        if (ClearsBeforeArrival(i, hit, u, gap)) continue;
        if (crossings != nullptr) {
          crossings->push_back({i, j, gap, hit.sigma, along});
          continue;
        }
        if (gap < best.gap) best = {gap, 0.0, hit.sigma, along, j};
        continue;
      }
      if (gap < best.gap)
        best = {gap, std::max(0.0, u.speed * std::cos(hit.rel)), hit.sigma, along, j};
    }
    return best;
  }

  // Gap from a driver's front to the end of the first ending lane on a path.
  double LaneEndGap(int i, const Piece* pieces, int num_pieces, double s_self) const {
    for (int k = 0; k < num_pieces; ++k) {
      const Piece& p = pieces[k];
      if (topo_.ends[p.lane]) return p.sigma0 + topo_.end_s_m[p.lane] - s_self - sc_.users[i].hl;
    }
    return kInf;
  }

  double Idm(const DriverParams& d, double v, double v_lead, double gap) const {
    return IdmAcceleration(d.idm, v, v_lead, gap, opt_.max_brake_mps2);
  }

  // --- give-way lines -----------------------------------------------------

  void FindGiveWay(int i) {
    const Vehicle& v = veh_[i];
    const User& me = sc_.users[i];
    const double front = v.s_m + me.hl;
    const int b = sc_.piece_begin[i], e = sc_.piece_begin[i + 1];
    double past_line = -kInf;  // how far the front is past the current lane's line
    for (int k = b; k < e; ++k) {
      const Piece& p = sc_.pieces[k];
      if (topo_.conflicts[p.lane].empty()) continue;
      const double line = p.sigma0 + topo_.give_way_s_m[p.lane];
      if (front >= line) {
        if (k == b) past_line = front - line, sc_.inside[i] = 1;
        continue;
      }
      sc_.give_way_piece[i] = k - b;
      break;
    }
    if (v.committed_lane >= 0 && v.committed_lane != v.lane()) {
      bool ahead = false;
      for (int k = b; k < e; ++k) ahead = ahead || sc_.pieces[k].lane == v.committed_lane;
      if (!ahead) veh_[i].committed_lane = -1;  // left it behind (or a lane change)
    }
    TrafficWorld::Scratch::Key& key = sc_.keys[i];
    key.index = i;
    const double vmax = v.params.idm.desired_speed_mps, a = v.params.idm.max_accel_mps2;
    const int gw = sc_.give_way_piece[i];
    if (gw < 0) {
      key.group = 0;
      key.t = sc_.inside[i] ? -past_line / std::max(v.speed_mps, 1.0) : 0.0;
      return;
    }
    const Piece& p = sc_.pieces[b + gw];
    const double d_line = p.sigma0 + topo_.give_way_s_m[p.lane] - front;
    key.t = EarliestArrival(d_line, v.speed_mps, a, vmax);
    if (v.params.stopped || sc_.inside[i] || veh_[i].committed_lane == p.lane) {
      key.group = 0;
    } else {
      const LaneCurve& c = net_.curve(p.lane);
      const double axis = opt_.priority_axis_rad;
      bool minor = false;
      if (!std::isnan(axis)) {  // off the priority road's axis (either direction)
        const double off = std::abs(WrapAngle(c.HeadingAt(topo_.give_way_s_m[p.lane]) - axis));
        minor = std::min(off, kPi - off) > kParallel_rad;
      }
      key.group = 1 + (minor ? 2 : 0) + topo_.turn_rank[p.lane];
    }
  }

  // --- leaders ------------------------------------------------------------

  void FindLeaders(int i) {
    if (veh_[i].params.stopped) return;
    const Piece* pieces = sc_.pieces.data() + sc_.piece_begin[i];
    const int np = sc_.piece_begin[i + 1] - sc_.piece_begin[i];
    sc_.leaders[i] = NearestLeader(i, pieces, np, veh_[i].s_m, veh_[i].lateral_m, &sc_.crossings);
    sc_.end_gap[i] = LaneEndGap(i, pieces, np, veh_[i].s_m);
  }

  // A vehicle queued behind one that has not crossed its give-way line yet
  // cannot go before it: its key is at least its leader's (so the vehicle
  // with the smallest key is always the head of its queue).
  void InheritQueueKeys() {
    for (int pass = 0; pass < n_; ++pass) {
      bool changed = false;
      for (int j = 0; j < n_; ++j) {
        const int l = sc_.leaders[j].user;
        if (l < 0 || l == ego_ || sc_.give_way_piece[l] < 0) continue;
        const auto& lp = sc_.pieces[sc_.piece_begin[l] + sc_.give_way_piece[l]];
        if (veh_[l].committed_lane == lp.lane || veh_[l].params.stopped) continue;
        if (sc_.keys[j] < sc_.keys[l]) sc_.keys[j] = sc_.keys[l], changed = true;
      }
      if (!changed) break;
    }
  }

  // Crossing users are leaders at speed 0, except that of two vehicles that
  // see each other crossing only the one with the larger key brakes.
  void ResolveCrossings() {
    for (const TrafficWorld::Scratch::Crossing& c : sc_.crossings) {
      const int i = c.vehicle, j = c.user;
      if (j != ego_) {
        bool mutual = false;
        for (const TrafficWorld::Scratch::Crossing& d : sc_.crossings)
          mutual = mutual || (d.vehicle == j && d.user == i);
        if (mutual && sc_.keys[i] < sc_.keys[j]) continue;
      }
      Leader& best = sc_.leaders[i];
      if (c.gap < best.gap) best = {c.gap, 0.0, c.sigma, c.along, j};
    }
    for (int i = 0; i < n_; ++i) {
      const Vehicle& v = veh_[i];
      if (v.params.stopped) continue;
      const Leader& l = sc_.leaders[i];
      const double follow = Idm(v.params, v.speed_mps, l.speed, l.gap);
      const double end = Idm(v.params, v.speed_mps, 0.0, sc_.end_gap[i]);
      sc_.accel_mobil[i] = sc_.accel[i] = std::min(follow, end);
      DriverStatus& st = status_[i];
      st.accel_mps2 = sc_.accel[i];
      if (end < follow) {
        st.leader = DriverStatus::kVirtual, st.gap_m = sc_.end_gap[i];
      } else {
        st.leader = l.user < 0 ? DriverStatus::kNone : l.user == ego_ ? DriverStatus::kEgo : l.user;
        st.gap_m = l.gap;
      }
    }
  }

  // --- gap acceptance -----------------------------------------------------

  // Sigma0 of `lane` in vehicle j's route window (previous lane + path), or
  // NaN when it is not there.
  double WindowSigma0(int j, int lane) const {
    if (sc_.prev_piece[j].lane == lane) return sc_.prev_piece[j].sigma0;
    for (int k = sc_.piece_begin[j]; k < sc_.piece_begin[j + 1]; ++k)
      if (sc_.pieces[k].lane == lane) return sc_.pieces[k].sigma0;
    return std::numeric_limits<double>::quiet_NaN();
  }
  double EgoSigma0(int lane) const {
    for (const Piece& p : sc_.ego_tree)
      if (p.lane == lane) return p.sigma0;
    return std::numeric_limits<double>::quiet_NaN();
  }

  void GapAcceptance(int i, double dt_s) {
    Vehicle& v = veh_[i];
    const int gw = sc_.give_way_piece[i];
    if (v.params.stopped || gw < 0) return;
    const Piece& p = sc_.pieces[sc_.piece_begin[i] + gw];
    const int c = p.lane;
    if (v.committed_lane == c) return;
    const User& me = sc_.users[i];
    const double front = v.s_m + me.hl;
    const double line = p.sigma0 + topo_.give_way_s_m[c];
    const double d_line = line - front;
    const IdmParams& idm = v.params.idm;
    const double vmax = idm.desired_speed_mps, a = idm.max_accel_mps2;
    // Past the point of no return: go.
    if (v.speed_mps * v.speed_mps / (2.0 * opt_.max_brake_mps2) > d_line) {
      v.committed_lane = c;
      return;
    }
    const double t_line = EarliestArrival(d_line, v.speed_mps, a, vmax);
    bool accept = true;
    for (const ConflictPoint& cp : topo_.conflicts[c]) {
      const double d_point = p.sigma0 + cp.s_m - front;
      const double t_arrive = EarliestArrival(d_point, v.speed_mps, a, vmax);
      const double clear_extra = 0.5 * net_.width_m(cp.other_lane) + kClearMargin_m;
      const double t_clear =
          EarliestArrival(d_point + 2.0 * me.hl + clear_extra, v.speed_mps, a, vmax);
      const double need =
          std::max(t_line + v.params.critical_gap_s, t_clear + kMinPostEncroachment_s);
      const double their_clear_extra = 0.5 * net_.width_m(c) + kClearMargin_m;
      // Whether user j (path coordinate `s_j` of its centre on a window where
      // the other lane starts at sigma0) leaves an acceptable gap.
      auto acceptable = [&](int j, double sigma0, double s_j, bool ego) {
        const User& u = sc_.users[j];
        const double d_j = sigma0 + cp.other_s_m - (s_j + u.hl);
        const double to_clear = d_j + 2.0 * u.hl + their_clear_extra;
        if (to_clear < 0) return true;  // already cleared
        double t_j;
        if (d_j <= 0) {
          t_j = 0.0;
        } else if (u.stopped) {
          t_j = kInf;
        } else if (ego) {
          if (u.speed >= kStoppedSpeed_mps)
            t_j = d_j / u.speed;
          else
            t_j = sc_.ego_tree.front().lane == cp.other_lane
                      ? EarliestArrival(d_j, u.speed, kEgoAccel_mps2, kEgoMaxSpeed_mps)
                      : kInf;
        } else {
          const IdmParams& q = veh_[j].params.idm;
          t_j = EarliestArrival(d_j, u.speed, q.max_accel_mps2, q.desired_speed_mps);
        }
        if (t_j >= need) return true;
        const double t_j_clear = u.speed >= kStoppedSpeed_mps ? to_clear / u.speed : kInf;
        return t_j_clear + kMinPostEncroachment_s <= t_arrive;
      };
      for (int j = 0; j < n_ && accept; ++j) {
        if (j == i || !(sc_.keys[j] < sc_.keys[i])) continue;
        const double sigma0 = WindowSigma0(j, cp.other_lane);
        if (std::isnan(sigma0)) continue;
        if (!acceptable(j, sigma0, veh_[j].s_m, false)) accept = false;
      }
      if (accept && Considers(i, ego_) && !sc_.ego_tree.empty()) {
        const double sigma0 = EgoSigma0(cp.other_lane);
        if (!std::isnan(sigma0) && !acceptable(ego_, sigma0, sc_.ego_s, true)) accept = false;
      }
      if (!accept) break;
    }
    // A driver held at the line waits reaction_gap_s more once its gap opens.
    if (!accept) {
      v.hesitation_left_s = v.params.reaction_gap_s;
    } else if (v.hesitation_left_s > 0) {
      v.hesitation_left_s = std::max(0.0, v.hesitation_left_s - dt_s);
      if (v.hesitation_left_s > 0) accept = false;
    }
    if (accept) {
      const double stopping = v.speed_mps * v.speed_mps / (2.0 * idm.comfort_decel_mps2);
      if (d_line <= stopping + kCommitMargin_m) {
        v.committed_lane = c;
        v.hesitation_left_s = 0.0;
      }
      return;
    }
    // Hold at the line: a stopped obstacle s0 - 1 m beyond it.
    const double gap = d_line + idm.min_gap_m - kStopBeforeLine_m;
    const double hold = Idm(v.params, v.speed_mps, 0.0, gap);
    DriverStatus& st = status_[i];
    st.yielding = true;
    if (hold < sc_.accel[i]) {
      sc_.accel[i] = hold;
      st.accel_mps2 = hold, st.leader = DriverStatus::kVirtual, st.gap_m = gap;
    }
  }

  // --- lane changes -------------------------------------------------------

  bool MobilTicks(int i, double dt_s, double time_s) const {
    const double phase = std::fmod(kMobilPhase * i, 1.0);
    const double now = std::floor(time_s / opt_.mobil_period_s + phase);
    const double before = std::floor((time_s - dt_s) / opt_.mobil_period_s + phase);
    return now > before;
  }

  // The nearest user behind position s_self on `lane` in its corridor.
  struct Follower {
    int user = -1;
    double s = 0, along = 0;
  };
  Follower NearestFollower(int i, int lane, double s_self) {
    const double half_w = 0.5 * net_.width_m(lane);
    Follower best;
    double best_s = -kInf;
    for (int j = 0; j <= n_; ++j) {
      if (!ConsidersNearby(i, j)) continue;
      const User& u = sc_.users[j];
      LaneCoords c;
      if (!CoordsOn(j, lane, false, &c)) continue;
      if (c.s > s_self || c.s < s_self - opt_.lookahead_m) continue;
      if (std::abs(c.rel) > kCrossingMin_rad) continue;  // only users driving along the lane
      const double across = Across(u, c.rel);
      if (c.lat + across <= -half_w || c.lat - across >= half_w) continue;
      if (c.s > best_s) best_s = c.s, best = {j, c.s, Along(u, c.rel)};
    }
    return best;
  }

  // The IDM parameters with which driver i predicts follower `user`.
  const DriverParams& FollowerParams(int i, int user) const {
    return user == ego_ ? veh_[i].params : veh_[user].params;
  }

  struct Candidate {
    bool change = false;
    double incentive = -kInf;
    int lane = -1;
    double s = 0, lat = 0;
    std::vector<int> route;
  };

  Candidate Evaluate(int i, int target, bool to_right) {
    Candidate out;
    const Vehicle& v = veh_[i];
    const User& me = sc_.users[i];
    const LaneCurve& tc = net_.curve(target);
    const LaneCurve::Frenet& f = Project(i, target);
    if (f.s_m < 0 || f.s_m > topo_.length_m[target]) return out;
    if (std::abs(f.lateral_m) > 1.5 * net_.width_m(target)) return out;
    if (std::abs(WrapAngle(tc.SegmentHeading(f.segment) - me.heading)) > kParallel_rad) return out;
    // The route from the target lane, heading where the old route went.
    double remaining = topo_.length_m[v.lane()] - v.s_m;
    for (std::size_t k = v.route_pos + 1; k < v.route.size(); ++k)
      remaining += topo_.length_m[v.route[k]];
    double hint = tc.HeadingAt(tc.length_m());
    if (v.route_pos + 1 < static_cast<int>(v.route.size())) {
      const LaneCurve& nc = net_.curve(v.route[v.route_pos + 1]);
      hint = nc.HeadingAt(nc.length_m());
    }
    out.route = RouteAlongSuccessors(
        net_, target, hint, std::max(remaining, opt_.lookahead_m + kLaneChangeRouteExtra_m));
    sc_.tmp_pieces.clear();
    AppendPath(out.route, 0, f.s_m, v.speed_mps, &sc_.tmp_pieces);
    const Piece* pieces = sc_.tmp_pieces.data();
    const int np = static_cast<int>(sc_.tmp_pieces.size());
    const double s_new = f.s_m;

    const Leader lead = NearestLeader(i, pieces, np, s_new, 0.0, nullptr);
    if (lead.gap < kMinChangeGap_m) return out;
    MobilInputs in;
    in.me_now = sc_.accel_mobil[i];
    in.me_after = std::min(Idm(v.params, v.speed_mps, lead.speed, lead.gap),
                           Idm(v.params, v.speed_mps, 0.0, LaneEndGap(i, pieces, np, s_new)));
    // The new follower.
    const Follower nf = NearestFollower(i, target, s_new);
    if (nf.user >= 0) {
      const User& u = sc_.users[nf.user];
      const double gap_back = s_new - nf.s - me.hl - nf.along;
      if (gap_back < kMinChangeGap_m) return out;
      if (!u.stopped) {
        const DriverParams& q = FollowerParams(i, nf.user);
        const double gap_to_lead =
            lead.user >= 0 ? lead.sigma - nf.s - nf.along - lead.along : kInf;
        in.new_follower_now = Idm(q, u.speed, lead.speed, gap_to_lead);
        in.new_follower_after = Idm(q, u.speed, v.speed_mps, gap_back);
      }
    }
    // The old follower.
    const Follower of = NearestFollower(i, v.lane(), v.s_m);
    if (of.user >= 0 && !sc_.users[of.user].stopped) {
      const User& u = sc_.users[of.user];
      const DriverParams& q = FollowerParams(i, of.user);
      const Leader& ml = sc_.leaders[i];
      in.old_follower_now = Idm(q, u.speed, v.speed_mps, v.s_m - of.s - me.hl - of.along);
      const double gap_to_my_leader = ml.user >= 0 ? ml.sigma - of.s - of.along - ml.along : kInf;
      in.old_follower_after = Idm(q, u.speed, ml.speed, gap_to_my_leader);
    }
    in.bias_mps2 = to_right ? v.params.mobil.right_bias_mps2 : -v.params.mobil.right_bias_mps2;
    const MobilDecision d = EvaluateMobil(v.params.mobil, in);
    out.change = d.change;
    out.incentive = d.incentive_mps2;
    out.lane = target;
    out.s = f.s_m;
    out.lat = f.lateral_m;
    return out;
  }

  void ConsiderLaneChange(int i) {
    Vehicle& v = veh_[i];
    const int lane = v.lane();
    if (v.params.stopped || v.lane_change_elapsed_s >= 0 || v.committed_lane >= 0 ||
        status_[i].yielding || !topo_.conflicts[lane].empty())
      return;
    if (!v.params.may_change_lanes && !topo_.ends[lane]) return;
    Candidate best;
    for (const bool to_right : {true, false}) {
      const int target = to_right ? net_.right(lane) : net_.left(lane);
      if (target < 0 || topo_.ends[target]) continue;
      Candidate c = Evaluate(i, target, to_right);
      if (c.change && c.incentive > best.incentive) best = std::move(c);
    }
    if (!best.change) return;
    v.route = std::move(best.route);
    v.route_pos = 0;
    v.s_m = best.s;
    v.lateral_m = best.lat;
    v.lane_change_from_m = best.lat;
    v.lane_change_elapsed_s = 0.0;
    v.committed_lane = -1;
    User& u = sc_.users[i];  // later deciders see it in its new lane
    u.lane = best.lane, u.s = best.s, u.lat = best.lat, u.changing = true;
    status_[i].changed_lane = true;
  }

  // --- motion -------------------------------------------------------------

  void Move(int i, double dt_s) {
    Vehicle& v = veh_[i];
    if (v.params.stopped) {
      v.speed_mps = 0.0;
      return;
    }
    const double a = sc_.accel[i];
    const double v0 = v.speed_mps;
    double v1 = v0 + a * dt_s;
    double dist;
    if (v1 < 0) {
      dist = a < 0 ? v0 * v0 / (-2.0 * a) : 0.0;
      v1 = 0.0;
    } else {
      dist = 0.5 * (v0 + v1) * dt_s;
    }
    v.speed_mps = v1;
    v.s_m += dist;
    while (v.route_pos + 1 < static_cast<int>(v.route.size()) && v.s_m > topo_.length_m[v.lane()]) {
      v.s_m -= topo_.length_m[v.lane()];
      ++v.route_pos;
    }
    if (v.lane_change_elapsed_s >= 0) {
      v.lane_change_elapsed_s += dt_s;
      if (v.lane_change_elapsed_s >= v.params.lane_change_duration_s) {
        v.lateral_m = 0.0;
        v.lane_change_elapsed_s = -1.0;
        v.lane_change_from_m = 0.0;
      } else {
        v.lateral_m = LaneChangeLateral(v).first;
      }
    }
    status_[i].accel_mps2 = a;
  }

  const LaneNetwork& net_;
  const TrafficWorld::Topology& topo_;
  const TrafficOptions& opt_;
  std::vector<Vehicle>& veh_;
  std::vector<DriverStatus>& status_;
  TrafficWorld::Scratch& sc_;
  const int n_;
  const int ego_;  // the ego's user index
};

void TrafficWorld::Step(const EgoView& ego, double dt_s, double time_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0))
    ThrowInvalid("traffic step: dt_s = {}: must be finite and > 0", dt_s);
  if (!std::isfinite(time_s)) ThrowInvalid("traffic step: time_s = {}: must be finite", time_s);
  if (ego.present) {
    const State& e = ego.state;
    if (!(std::isfinite(e.x_m) && std::isfinite(e.y_m) && std::isfinite(e.heading_rad) &&
          std::isfinite(e.speed_mps)))
      ThrowInvalid("traffic step: ego state ({}, {}, {}, {}): must be finite", e.x_m, e.y_m,
                   e.heading_rad, e.speed_mps);
    if (!(ego.size.length_m > 0 && ego.size.width_m > 0 && std::isfinite(ego.size.length_m) &&
          std::isfinite(ego.size.width_m)))
      ThrowInvalid("traffic step: ego size = {} x {} m: both must be finite and > 0",
                   ego.size.length_m, ego.size.width_m);
  }
  TrafficStep(*network_, *topology_, options_, vehicles_, status_, *scratch_.p)
      .Run(ego, dt_s, time_s);
}

// ---------------------------------------------------------------------------
// FromPoses.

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
