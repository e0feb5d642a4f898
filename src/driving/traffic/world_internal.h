// Internal to the traffic module: the per-step working state and the class
// whose methods are the rules of one step (docs/traffic.md). Each rule lives in
// its own file: path occupancy and lane ends (path_occupancy.cc), priority
// (priority.cc), gap acceptance (gap_acceptance.cc), MOBIL lane changes
// (lane_change.cc); world.cc runs them in order and moves the vehicles.
// Lengths in metres along a lane or a path, times in seconds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "driving/map/lane_geometry.h"
#include "driving/traffic/topology.h"
#include "driving/traffic/traffic.h"

namespace hindsight {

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
    double gap = std::numeric_limits<double>::infinity(), speed = 0, sigma = 0, along = 0;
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

// The rules of one step over one world's state (a helper with access to
// TrafficWorld's private types; docs/traffic.md describes the rules).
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

  // Every rule, in order, then the motion (world.cc).
  void Run(const EgoView& ego, double dt_s, double time_s);

  // Lateral offset and its rate (m/s) of vehicle v's lane change.
  static std::pair<double, double> LaneChangeLateral(const Vehicle& v);
  // The yaw (rad) of a lane change relative to the lane: atan2(dlateral/dt,
  // max(v, 1 m/s)), at most kMaxLaneChangeYaw_rad either way.
  static double LaneChangeYaw(const Vehicle& v);
  // Earliest time (s) to cover d_m starting at v_mps, accelerating at a_mps2 up
  // to vmax_mps (then cruising); 0 for d <= 0, inf when it never gets there.
  static double EarliestArrival(double d_m, double v_mps, double a_mps2, double vmax_mps);

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kPi = std::numbers::pi;
  static constexpr double kCrossingMin_rad = kPi / 4;  // crossing users: 45°..135° to the path
  static constexpr double kCrossingMax_rad = 3 * kPi / 4;
  static constexpr double kParallel_rad = kPi / 6;    // a lane-change target runs within 30°
  static constexpr double kStoppedSpeed_mps = 0.5;    // slower counts as standing
  static constexpr double kConflictHorizon_s = 10.0;  // paths reach at least v * this for conflicts

  // --- users (world.cc) ---------------------------------------------------

  // The road users of this step (every vehicle, then the ego) and empty
  // per-step buffers.
  void Prepare(const EgoView& ego);

  // --- path occupancy and lane ends (path_occupancy.cc) -------------------

  // Whether a user heading `rel_heading_rad` relative to a path crosses it
  // (45°..135° either way) rather than follows it.
  static bool IsCrossing(double rel_heading_rad);

  // How far a path reaches: the lookahead, and for conflicts v * 10 s.
  double Reach(double speed) const {
    return std::max(opt_.lookahead_m, speed * kConflictHorizon_s);
  }

  // Appends the path of a driver on route[pos..] at arc length s to `out`.
  void AppendPath(const std::vector<int>& route, int pos, double s, double speed,
                  std::vector<Piece>* out) const;
  // Vehicle i's path (its pieces in sc_.pieces) and the lane before it.
  void BuildPath(int i);
  // The projection of `user` onto `lane`, cached for the step.
  const LaneCurve::Frenet& Project(int user, int lane);

  // A user in the coordinates of `lane`: (s, lateral, heading relative to
  // the lane). False when it is too far from the lane's centreline polyline
  // to matter (only checked when `within_ends`: the caller wants s within
  // the lane, not on its extensions). A vehicle changing into the lane
  // counts as at its centre (its new followers react at once, as in MOBIL).
  struct LaneCoords {
    double s, lat, rel;
  };
  bool CoordsOn(int user, int lane, bool within_ends, LaneCoords* out);

  // Half extent (m) of a user's box along / across a direction at `rel`
  // (rad) to its heading.
  static double Along(const User& u, double rel) {
    return u.hl * std::abs(std::cos(rel)) + u.hw * std::abs(std::sin(rel));
  }
  static double Across(const User& u, double rel) {
    return u.hl * std::abs(std::sin(rel)) + u.hw * std::abs(std::cos(rel));
  }

  // Where `user` lies on a path ahead of a driver at path coordinate s_self
  // with lateral offset lat_self; false when it is not in the path within
  // `horizon` (docs/traffic.md, "Path occupancy").
  struct Hit {
    double sigma, rel;
    double lat, across, lo, hi;  // its lateral offset and half extent, the corridor
  };
  bool LocateAhead(const Piece* pieces, int num_pieces, double s_self, double lat_self,
                   double horizon, int user, Hit* hit);

  // Whether a crossing user leaves the corridor (at its speed) 0.5 s before
  // driver i could reach it (accelerating as hard as it would).
  bool ClearsBeforeArrival(int i, const Hit& hit, const User& u, double gap) const;

  // Whether driver i reacts to `user` at all (not itself, present, the ego
  // only when it reacts to the robot).
  bool Considers(int i, int user) const {
    if (user == i) return false;
    const User& u = sc_.users[user];
    if (!u.active) return false;
    return user != ego_ || veh_[i].params.reacts_to_ego;
  }

  // Whether driver i considers `user` and that user's centre is within the
  // lookahead (plus i's half length and a 20 m margin) of i's centre: the
  // cheap pre-filter of the leader and follower searches.
  bool ConsidersNearby(int i, int user) const;

  // The nearest car-following leader of a driver (vehicle i's body) on a
  // path; crossing users are appended to `crossings` when not null, else
  // count as leaders at speed 0.
  Leader NearestLeader(int i, const Piece* pieces, int num_pieces, double s_self, double lat_self,
                       std::vector<TrafficWorld::Scratch::Crossing>* crossings);

  // Gap from a driver's front to the end of the first ending lane on a path.
  double LaneEndGap(int i, const Piece* pieces, int num_pieces, double s_self) const;

  // IDM of driver `d` with this world's braking limit.
  double Idm(const DriverParams& d, double v, double v_lead, double gap) const {
    return IdmAcceleration(d.idm, v, v_lead, gap, opt_.max_brake_mps2);
  }

  // Vehicle i's nearest leader (crossing users set aside for
  // ResolveCrossings) and its gap to a lane end.
  void FindLeaders(int i);

  // --- priority (priority.cc) ---------------------------------------------

  // The give-way line ahead of vehicle i and its priority key.
  void FindGiveWay(int i);

  // A vehicle queued behind one that has not crossed its give-way line yet
  // cannot go before it: its key is at least its leader's (so the vehicle
  // with the smallest key is always the head of its queue).
  void InheritQueueKeys();

  // Crossing users are leaders at speed 0, except that of two vehicles that
  // see each other crossing only the one with the larger key brakes.
  void ResolveCrossings();

  // --- gap acceptance (gap_acceptance.cc) ---------------------------------

  // The ego's lane and the lanes it may drive into (every successor branch),
  // for gap acceptance only.
  void BuildEgoTree();

  // Sigma0 of `lane` in vehicle j's route window (previous lane + path), or
  // NaN when it is not there.
  double WindowSigma0(int j, int lane) const;
  // Sigma0 of `lane` in the ego's tree, or NaN.
  double EgoSigma0(int lane) const;

  // Vehicle i at its give-way line: accepts the gap, commits, or holds.
  void GapAcceptance(int i, double dt_s);

  // --- lane changes (lane_change.cc) --------------------------------------

  // Whether vehicle i's MOBIL period ticks in this step.
  bool MobilTicks(int i, double dt_s, double time_s) const;

  // The nearest user behind position s_self on `lane` in its corridor.
  struct Follower {
    int user = -1;
    double s = 0, along = 0;
  };
  Follower NearestFollower(int i, int lane, double s_self);

  // The IDM parameters with which driver i predicts follower `user`.
  const DriverParams& FollowerParams(int i, int user) const {
    return user == ego_ ? veh_[i].params : veh_[user].params;
  }

  // A lane change of vehicle i to `target` as MOBIL judges it.
  struct Candidate {
    bool change = false;
    double incentive = -kInf;
    int lane = -1;
    double s = 0, lat = 0;
    std::vector<int> route;
  };
  Candidate Evaluate(int i, int target, bool to_right);

  // Starts the best safe, worthwhile lane change of vehicle i, if any.
  void ConsiderLaneChange(int i);

  // --- motion (world.cc) --------------------------------------------------

  // Applies vehicle i's acceleration over dt_s: speed, arc length, the next
  // lane of its route, the lane change's lateral profile.
  void Move(int i, double dt_s);

  const LaneNetwork& net_;
  const TrafficWorld::Topology& topo_;
  const TrafficOptions& opt_;
  std::vector<Vehicle>& veh_;
  std::vector<DriverStatus>& status_;
  TrafficWorld::Scratch& sc_;
  const int n_;
  const int ego_;  // the ego's user index
};

}  // namespace hindsight
