#include "driving/planning/tree_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/prediction/constant_velocity.h"
#include "geometry/box.h"

namespace hindsight {
namespace {

constexpr double kDt = 0.1;
constexpr double kLaneWidth = 3.6;
constexpr int kH = 30;
const BoxSize kCar{4.5, 1.9};
const BoxSize kTruck{10.0, 2.5};

// A straight one-way road along +x with `lanes` lanes, lane i centred at
// y = i · 3.6 ("l0" rightmost), from x = −100 to 600, limit 25 m/s.
RoadMap StraightRoad(int lanes) {
  RoadMap map;
  for (int i = 0; i < lanes; ++i) {
    Lane lane;
    lane.id = "l" + std::to_string(i);
    lane.centerline = {{-100.0, i * kLaneWidth}, {600.0, i * kLaneWidth}};
    lane.width_m = kLaneWidth;
    if (i + 1 < lanes) lane.left = "l" + std::to_string(i + 1);
    if (i > 0) lane.right = "l" + std::to_string(i - 1);
    lane.speed_limit_mps = 25.0;
    map.lanes.push_back(lane);
  }
  return map;
}

AgentTrack Track(int agent, const std::string& id, const State& now, const BoxSize& size) {
  AgentTrack t;
  t.agent = agent;
  t.id = id;
  t.size = size;
  t.history = {now};
  t.observed = {1};
  return t;
}

// A scene on a straight road: the ego in lane `ego_lane`, planning along it.
struct World {
  World(int lanes, int ego_lane, double ego_x_m, double ego_speed_mps)
      : network(StraightRoad(lanes)), reference(network.curve(ego_lane)) {
    scene.dt_s = kDt;
    scene.step = 10;
    scene.lanes = &network;
    scene.ego = Track(0, "ego", {ego_x_m, ego_lane * kLaneWidth, 0.0, ego_speed_mps}, kCar);
  }
  void AddHuman(const State& now, const BoxSize& size) {
    const int n = static_cast<int>(scene.humans.size());
    scene.humans.push_back(Track(n + 1, "a" + std::to_string(n + 1), now, size));
  }
  PlanningProblem Problem() const {
    PlanningProblem p;
    p.scene = &scene;
    p.reference = &reference;
    p.lane_width_m = kLaneWidth;
    p.speed_limit_mps = 25.0;
    return p;
  }
  LaneNetwork network;
  LaneCurve reference;
  SceneSnapshot scene;
};

// The planner with its grid unfiltered by the map (end_on_lane off): the
// tests that count the tree's shape want every grid point.
TreePlanner FullGridPlanner() {
  TreePlannerOptions o;
  o.end_on_lane = false;
  return TreePlanner(o);
}

// Wraps a predictor and records every call.
class RecordingPredictor final : public Predictor {
 public:
  explicit RecordingPredictor(const Predictor& inner) : inner_(inner) {}
  std::string name() const override { return "recording"; }
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override {
    calls.push_back(plans);
    return inner_.Predict(scene, plans);
  }
  mutable std::vector<EgoPlans> calls;

 private:
  const Predictor& inner_;
};

// Returns given joint futures for every plan: paths[k][a] is human a's H
// positions under mode k, of probability probs[k].
class FixedFuturesPredictor final : public Predictor {
 public:
  FixedFuturesPredictor(std::vector<std::vector<std::vector<Point2>>> paths,
                        std::vector<double> probs)
      : paths_(std::move(paths)), probs_(std::move(probs)) {}
  std::string name() const override { return "fixed"; }
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override {
    const int A = static_cast<int>(scene.humans.size()), K = static_cast<int>(probs_.size());
    Prediction p;
    p.Resize(plans.num_plans, A, K, plans.horizon);
    for (int b = 0; b < plans.num_plans; ++b) {
      for (int a = 0; a < A; ++a) {
        for (int k = 0; k < K; ++k) {
          p.probs[(static_cast<std::size_t>(b) * A + a) * K + k] = probs_[k];
          for (int h = 0; h < plans.horizon; ++h) {
            p.positions[((static_cast<std::size_t>(b) * A + a) * K + k) * plans.horizon + h] =
                paths_[k][a][h];
          }
        }
      }
    }
    return p;
  }

 private:
  std::vector<std::vector<std::vector<Point2>>> paths_;
  std::vector<double> probs_;
};

// Three joint modes per human: constant velocity drifting 0, +1 and −1 m/s
// sideways, probabilities 0.5, 0.3, 0.2.
class DriftPredictor final : public Predictor {
 public:
  std::string name() const override { return "drift"; }
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override {
    const int A = static_cast<int>(scene.humans.size()), K = 3;
    const double drift_mps[K] = {0.0, 1.0, -1.0}, prob[K] = {0.5, 0.3, 0.2};
    Prediction p;
    p.Resize(plans.num_plans, A, K, plans.horizon);
    for (int b = 0; b < plans.num_plans; ++b) {
      for (int a = 0; a < A; ++a) {
        const State& s = scene.humans[a].history.back();
        for (int k = 0; k < K; ++k) {
          p.probs[(static_cast<std::size_t>(b) * A + a) * K + k] = prob[k];
          for (int h = 0; h < plans.horizon; ++h) {
            const double t = (h + 1) * scene.dt_s;
            p.positions[((static_cast<std::size_t>(b) * A + a) * K + k) * plans.horizon + h] = {
                s.x_m + t * s.speed_mps * std::cos(s.heading_rad),
                s.y_m + t * (s.speed_mps * std::sin(s.heading_rad) + drift_mps[k])};
          }
        }
      }
    }
    return p;
  }
};

std::span<const State> Leaf(const PlanResult& r, int leaf) {
  return {r.candidates.data() + static_cast<std::size_t>(leaf) * r.horizon,
          static_cast<std::size_t>(r.horizon)};
}

// Smallest separating-axis gap between the leaf and a human that keeps its
// current state for the whole horizon.
double MinGapToStatic(const PlanResult& r, int leaf, const AgentTrack& human,
                      const BoxSize& ego_size) {
  double gap = 1e9;
  const OrientedBox other = OrientedBox::FromState(human.history.back(), human.size);
  for (const State& row : Leaf(r, leaf)) {
    gap = std::min(gap, SeparatingAxisGap(OrientedBox::FromState(row, ego_size), other));
  }
  return gap;
}

TEST(TreePlannerTest, KeepsItsLaneAndSpeedOnAnEmptyRoad) {
  World w(3, 1, 0.0, 24.0);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  // Nothing to avoid: the first leaf (keep, keep) costs only progress, and
  // every other leaf pays control effort or the lane term.
  EXPECT_EQ(r.executed, 0);
  EXPECT_EQ(r.executed_branch, 0);
  for (const State& row : Leaf(r, r.executed)) {
    EXPECT_NEAR(row.y_m, kLaneWidth, 1e-9);
    EXPECT_NEAR(row.heading_rad, 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(row.speed_mps, 24.0);
  }
  EXPECT_NEAR(Leaf(r, r.executed).back().x_m, 24.0 * 3.0, 1e-6);
  // R = 0.3 · (2/π) · atan(72 / 72): progress only.
  EXPECT_NEAR(r.expected_cost, -0.3 * 0.5, 1e-9);
  ASSERT_EQ(r.executed_mode_rewards.size(), 1u);
  EXPECT_NEAR(r.executed_mode_rewards[0], 0.15, 1e-9);
  EXPECT_EQ(r.executed_mode_probs, std::vector<double>{1.0});
}

TEST(TreePlannerTest, BuildsAtMostOneHundredFeasibleLeavesAndPredictsOnce) {
  World w(3, 1, 0.0, 20.0);
  w.AddHuman({-20.0, 0.0, 0.0, 20.0}, kCar);
  w.AddHuman({60.0, 7.2, 0.0, 15.0}, kCar);
  const ConstantVelocityPredictor cv;
  const RecordingPredictor recorder(cv);
  const PlanResult r = FullGridPlanner().Plan(w.Problem(), recorder);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  // At 20 m/s every default child of every node is feasible: 10 × 10.
  EXPECT_EQ(r.num_candidates, 100);
  EXPECT_EQ(r.horizon, kH);
  ASSERT_EQ(r.candidates.size(), 100u * kH);
  ASSERT_EQ(r.leaf_branch.size(), 100u);
  const State& ego = w.scene.ego.history.back();
  for (int leaf = 0; leaf < r.num_candidates; ++leaf) {
    EXPECT_EQ(r.leaf_branch[leaf], leaf / 10);
    const FeasibilityReport f = CheckFeasibility(ego, Leaf(r, leaf), kDt, FeasibilityLimits{});
    EXPECT_TRUE(f.feasible) << "leaf " << leaf << ": " << f.reason;
  }
  ASSERT_EQ(recorder.calls.size(), 1u);
  const EgoPlans& plans = recorder.calls[0];
  ASSERT_EQ(plans.num_plans, 10);
  ASSERT_EQ(plans.horizon, kH);
  EXPECT_EQ(r.prediction.num_plans, 10);
  EXPECT_EQ(r.prediction.num_humans, 2);
  for (int leaf = 0; leaf < r.num_candidates; ++leaf) {
    for (int h = 0; h < 15; ++h) {
      const State& a = Leaf(r, leaf)[h];
      const State& b = plans.at(r.leaf_branch[leaf], h);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof(State)), 0) << "leaf " << leaf << " row " << h;
    }
  }
  // The continuation holds the first stage's end speed and lateral offset.
  for (int b = 0; b < plans.num_plans; ++b) {
    const State& end = plans.at(b, 14);
    for (int h = 15; h < kH; ++h) {
      EXPECT_DOUBLE_EQ(plans.at(b, h).speed_mps, end.speed_mps) << b;
      EXPECT_NEAR(plans.at(b, h).y_m, end.y_m, 1e-9) << b;
    }
  }
  // First-stage order (lateral 0, −1, +1 × accel 0, −2, +1.5, then the hard
  // brake): end lanes and speeds.
  const double end_y[10] = {3.6, 3.6, 3.6, 0.0, 0.0, 0.0, 7.2, 7.2, 7.2, 3.6};
  const double end_v[10] = {20.0, 17.0, 22.25, 20.0, 17.0, 22.25, 20.0, 17.0, 22.25, 12.5};
  for (int b = 0; b < 10; ++b) {
    EXPECT_NEAR(plans.at(b, 14).y_m, end_y[b], 1e-9) << b;
    EXPECT_NEAR(plans.at(b, 14).speed_mps, end_v[b], 1e-12) << b;
  }
}

TEST(TreePlannerTest, DropsChildrenEndingAboveTheSpeedLimitPlusMargin) {
  // At 24 m/s (limit 25 + 1): +1.5 m/s² ends at 26.25 and is dropped from the
  // first stage (7 nodes) and from the second stage of nodes ending at 24
  // (7 children) but not of those ending at 21 or 16.5 (10 children):
  // 3 · 7 + 3 · 10 + 10 = 61 leaves.
  World w(3, 1, 0.0, 24.0);
  const ConstantVelocityPredictor cv;
  const RecordingPredictor recorder(cv);
  const PlanResult r = FullGridPlanner().Plan(w.Problem(), recorder);
  EXPECT_EQ(r.num_candidates, 61);
  ASSERT_EQ(recorder.calls.size(), 1u);
  EXPECT_EQ(recorder.calls[0].num_plans, 7);
  for (int leaf = 0; leaf < r.num_candidates; ++leaf) {
    for (const State& row : Leaf(r, leaf)) EXPECT_LE(row.speed_mps, 26.0);
  }
}

TEST(TreePlannerTest, AvoidsAStoppedVehicleAheadInItsLane) {
  World w(3, 1, 0.0, 15.0);
  w.AddHuman({35.0, kLaneWidth, 0.0, 0.0}, kCar);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  // Keeping lane and speed would hit it.
  EXPECT_LT(MinGapToStatic(r, 0, w.scene.humans[0], kCar), 0.0);
  EXPECT_GT(MinGapToStatic(r, r.executed, w.scene.humans[0], kCar), 0.5);
}

TEST(TreePlannerTest, ChangesLaneAroundAStoppedTruckWhenTheNextLaneIsFree) {
  World w(2, 0, 0.0, 15.0);
  w.AddHuman({40.0, 0.0, 0.0, 0.0}, kTruck);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  const std::span<const State> leaf = Leaf(r, r.executed);
  EXPECT_NEAR(leaf.back().y_m, kLaneWidth, 1e-6);  // in the left lane
  EXPECT_GE(leaf.back().speed_mps, 13.0);          // without braking hard
  EXPECT_GT(MinGapToStatic(r, r.executed, w.scene.humans[0], kCar), 0.5);
}

TEST(TreePlannerTest, BrakesBehindAStoppedTruckWhenTheNextLaneIsTaken) {
  World w(2, 0, 0.0, 15.0);
  w.AddHuman({45.0, 0.0, 0.0, 0.0}, kTruck);
  w.AddHuman({0.0, kLaneWidth, 0.0, 15.0}, kCar);  // alongside in the left lane
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  const std::span<const State> leaf = Leaf(r, r.executed);
  for (const State& row : leaf) EXPECT_NEAR(row.y_m, 0.0, 1e-6);  // stays in its lane
  EXPECT_LT(leaf.back().speed_mps, 10.0);                         // brakes
  EXPECT_GT(MinGapToStatic(r, r.executed, w.scene.humans[0], kCar), 0.5);
  for (int h = 0; h < kH; ++h) {
    const State other{15.0 * (h + 1) * kDt, kLaneWidth, 0.0, 15.0};
    EXPECT_GT(SeparatingAxisGap(OrientedBox::FromState(leaf[h], kCar),
                                OrientedBox::FromState(other, kCar)),
              0.5);
  }
}

TEST(TreePlannerTest, ExecutesTheChildOfTheMostLikelyScenarioUnderTheTreePolicy) {
  // A car stopped 40 m ahead in the ego's lane of a two-lane road: under
  // mode 0 (p = 0.55) it stays, under mode 1 (p = 0.45) it drives off at
  // 15 m/s. The left lane is free.
  World w(2, 0, 0.0, 15.0);
  w.AddHuman({40.0, 0.0, 0.0, 0.0}, kCar);
  const double p0 = 0.55, p1 = 0.45;
  std::vector<std::vector<std::vector<Point2>>> paths(2, std::vector<std::vector<Point2>>(1));
  for (int h = 0; h < kH; ++h) {
    paths[0][0].push_back({40.0, 0.0});
    paths[1][0].push_back({40.0 + 15.0 * (h + 1) * kDt, 0.0});
  }
  const FixedFuturesPredictor predictor(paths, {p0, p1});
  const TreePlanner planner = FullGridPlanner();
  const PlanResult r = planner.Plan(w.Problem(), predictor);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  ASSERT_EQ(r.num_candidates, 100);

  // Independent costs L(leaf, k) = −R_tpp (exact evaluation) against the
  // same futures: the car moves along +x or stands still, heading 0.
  const TppReward reward(planner.options().cost);
  const int K = r.num_candidates;
  std::vector<std::vector<double>> cost(2, std::vector<double>(K));
  for (int k = 0; k < 2; ++k) {
    std::vector<AgentFuture> futures(1);
    futures[0].size = kCar;
    futures[0].observed.assign(kH, 1);
    for (int h = 0; h < kH; ++h) {
      futures[0].states.push_back({paths[k][0][h].x_m, 0.0, 0.0, k == 0 ? 0.0 : 15.0});
    }
    const RewardContext ctx{w.scene.ego.history.back(), kCar, kDt, kH, futures,
                            &w.network.locator()};
    std::vector<double> rewards(K);
    reward.EvaluateExact(ctx, r.candidates, rewards);
    for (int leaf = 0; leaf < K; ++leaf) cost[k][leaf] = -rewards[leaf];
  }
  const int B = r.leaf_branch.back() + 1;
  const auto best_child = [&](int b, int k) {
    int best = -1;
    for (int leaf = 0; leaf < K; ++leaf) {
      if (r.leaf_branch[leaf] == b && (best < 0 || cost[k][leaf] < cost[k][best])) best = leaf;
    }
    return best;
  };
  const auto value = [&](int b) {
    return p0 * cost[0][best_child(b, 0)] + p1 * cost[1][best_child(b, 1)];
  };
  int i_star = 0;
  for (int b = 1; b < B; ++b) {
    if (value(b) < value(i_star)) i_star = b;
  }
  EXPECT_EQ(r.executed_branch, i_star);
  EXPECT_EQ(r.executed, best_child(i_star, 0));  // k_ml = 0
  EXPECT_NEAR(r.expected_cost, value(i_star), 1e-9);
  ASSERT_EQ(r.executed_mode_probs.size(), 2u);
  EXPECT_DOUBLE_EQ(r.executed_mode_probs[0], p0);
  EXPECT_DOUBLE_EQ(r.executed_mode_probs[1], p1);
  EXPECT_NEAR(r.executed_mode_rewards[0], -cost[0][r.executed], 1e-9);
  EXPECT_NEAR(r.executed_mode_rewards[1], -cost[1][r.executed], 1e-9);

  // What that means here: keep lane and speed through the first stage
  // (branch 0), then change to the left lane if the car stays (the executed
  // leaf, child (+1, 0) = leaf 6) or keep going if it leaves (leaf 0).
  EXPECT_EQ(r.executed_branch, 0);
  EXPECT_EQ(r.executed, 6);
  EXPECT_EQ(best_child(0, 1), 0);
  EXPECT_NEAR(Leaf(r, r.executed).back().y_m, kLaneWidth, 1e-9);
  EXPECT_GT(MinGapToStatic(r, r.executed, w.scene.humans[0], kCar), 0.5);
  // Both simpler rules would change lanes at once instead (branch 6, the
  // first-stage (+1, 0)): committing to one leaf for both scenarios
  // (argmin over leaves of Σ_k p_k L) and planning for the most likely
  // scenario only (argmin over leaves of L(·, 0)).
  int committed = 0, most_likely_only = 0;
  for (int leaf = 1; leaf < K; ++leaf) {
    if (p0 * cost[0][leaf] + p1 * cost[1][leaf] <
        p0 * cost[0][committed] + p1 * cost[1][committed]) {
      committed = leaf;
    }
    if (cost[0][leaf] < cost[0][most_likely_only]) most_likely_only = leaf;
  }
  EXPECT_EQ(r.leaf_branch[committed], 6);
  EXPECT_EQ(r.leaf_branch[most_likely_only], 6);
}

TEST(TreePlannerTest, ChangesOnlyIntoLanesThatExist) {
  // Ego in the right lane of two: no child may end right of it (the
  // shoulder), so the tree is the 10-child grid minus the three "-1" lateral
  // targets at each stage, and from the left lane minus the "+1" ones.
  World w(2, 0, 0.0, 15.0);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  // First stage: 3 keep + 3 left + brake = 7 nodes; second stage from a
  // right-lane node 7 children, from a left-lane node 7 (3 keep, 3 right, brake).
  EXPECT_EQ(r.prediction.num_plans, 7);
  EXPECT_EQ(r.num_candidates, 49);
  for (int k = 0; k < r.num_candidates; ++k)
    for (const State& row : Leaf(r, k)) {
      EXPECT_GE(row.y_m, -1e-9) << "leaf " << k;
      EXPECT_LE(row.y_m, kLaneWidth + 1e-9) << "leaf " << k;
    }
  // Without the filter the same scene has the full grid (100 leaves).
  EXPECT_EQ(FullGridPlanner().Plan(w.Problem(), cv).num_candidates, 100);
}

TEST(TreePlannerTest, NeverPlansIntoOncomingTraffic) {
  // Lane 1 runs the other way (-x): it is no lane for the ego to change into.
  RoadMap map = StraightRoad(2);
  std::reverse(map.lanes[1].centerline.begin(), map.lanes[1].centerline.end());
  map.lanes[1].right.reset();
  map.lanes[0].left.reset();
  World w(2, 0, 0.0, 15.0);
  w.network = LaneNetwork(map);
  w.reference = w.network.curve(0);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  EXPECT_EQ(r.prediction.num_plans, 4);  // keep x 3 accelerations + hard brake
  EXPECT_EQ(r.num_candidates, 16);
  for (int k = 0; k < r.num_candidates; ++k)
    for (const State& row : Leaf(r, k)) EXPECT_NEAR(row.y_m, 0.0, 1e-9) << "leaf " << k;
}

TEST(TreePlannerTest, PlansAreBitwiseDeterministic) {
  World w(3, 1, 0.0, 15.0);
  w.AddHuman({35.0, kLaneWidth, 0.0, 0.0}, kCar);
  w.AddHuman({-10.0, 0.0, 0.0, 18.0}, kCar);
  const DriftPredictor predictor;
  const TreePlanner planner;
  const PlanResult a = planner.Plan(w.Problem(), predictor);
  const PlanResult b = planner.Plan(w.Problem(), predictor);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  EXPECT_EQ(
      std::memcmp(a.candidates.data(), b.candidates.data(), a.candidates.size() * sizeof(State)),
      0);
  EXPECT_EQ(a.executed, b.executed);
  EXPECT_EQ(a.leaf_branch, b.leaf_branch);
  EXPECT_EQ(a.executed_mode_rewards, b.executed_mode_rewards);  // exact doubles
  EXPECT_EQ(a.executed_mode_probs, b.executed_mode_probs);
  EXPECT_EQ(std::memcmp(&a.expected_cost, &b.expected_cost, sizeof(double)), 0);
}

TEST(TreePlannerTest, HandlesAnEmptySceneWithOneScenario) {
  World w(1, 0, 0.0, 10.0);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  EXPECT_EQ(r.prediction.num_humans, 0);
  EXPECT_EQ(r.executed_mode_probs, std::vector<double>{1.0});
  ASSERT_EQ(r.executed_mode_rewards.size(), 1u);
  EXPECT_DOUBLE_EQ(r.executed_mode_rewards[0], -r.expected_cost);
}

TEST(TreePlannerTest, StartsFromAStandstillAlongItsLane) {
  World w(3, 1, 0.0, 0.0);
  const ConstantVelocityPredictor cv;
  const PlanResult r = TreePlanner().Plan(w.Problem(), cv);
  ASSERT_EQ(r.status, PlanResult::Status::kOk);
  // From rest no lane change is reachable; every leaf stays in the lane.
  for (const State& row : r.candidates) EXPECT_NEAR(row.y_m, kLaneWidth, 1e-9);
  // First stage: (0,0) (0,−2) (0,+1.5) (−1,0) (−1,−2) (+1,0) (+1,−2) brake;
  // all but (0,+1.5) stand still. Executed: accelerate to 2.25 m/s, then
  // hold it: R = 0.3 · (2/π) · atan(5.0625 / 6) − 0.05 · 15 · 1.5² / 30,
  // ahead of accelerating on (more control effort than progress).
  EXPECT_EQ(r.executed_branch, 2);
  const std::span<const State> leaf = Leaf(r, r.executed);
  EXPECT_NEAR(leaf[14].speed_mps, 2.25, 1e-12);
  EXPECT_NEAR(leaf.back().speed_mps, 2.25, 1e-12);
  EXPECT_NEAR(leaf.back().x_m, 5.0625, 1e-9);
  const double reward = 0.3 * (2.0 / std::numbers::pi) * std::atan(5.0625 / 6.0) - 0.05 * 1.125;
  EXPECT_NEAR(r.expected_cost, -reward, 1e-9);
}

TEST(TreePlannerTest, FallsBackToMaximumBrakingWhenNoChildIsFeasible) {
  World w(2, 0, 0.0, 10.0);
  w.AddHuman({30.0, kLaneWidth, 0.0, 10.0}, kCar);
  TreePlannerOptions o;
  o.lateral_offsets_lanes = {0.0};
  o.accelerations_mps2 = {-3.0};
  o.limits.min_accel_mps2 = -1.0;  // every grid point and the hard brake break it
  const ConstantVelocityPredictor cv;
  const RecordingPredictor recorder(cv);
  const PlanResult r = TreePlanner(o).Plan(w.Problem(), recorder);
  EXPECT_EQ(r.status, PlanResult::Status::kNoFeasibleCandidate);
  ASSERT_EQ(r.num_candidates, 1);
  EXPECT_EQ(r.executed, 0);
  EXPECT_EQ(r.leaf_branch, std::vector<int>{0});
  ASSERT_EQ(recorder.calls.size(), 1u);
  ASSERT_EQ(recorder.calls[0].num_plans, 1);
  for (int h = 0; h < kH; ++h) {
    const State& row = Leaf(r, 0)[h];
    const double t = (h + 1) * kDt;
    EXPECT_NEAR(row.speed_mps, 10.0 - t, 1e-9);
    EXPECT_NEAR(row.x_m, 10.0 * t - 0.5 * t * t, 1e-9);
    EXPECT_EQ(row.y_m, 0.0);
    EXPECT_EQ(std::memcmp(&row, &recorder.calls[0].at(0, h), sizeof(State)), 0);
  }
  EXPECT_EQ(r.executed_mode_probs, std::vector<double>{1.0});
  EXPECT_DOUBLE_EQ(r.executed_mode_rewards[0], -r.expected_cost);
}

TEST(TreePlannerOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_EQ(TreePlannerOptions{}.Validate(), "");
  const auto message = [](auto mutate) {
    TreePlannerOptions o;
    mutate(o);
    return o.Validate();
  };
  EXPECT_NE(message([](auto& o) { o.stage_duration_s = 0.0; }).find("stage_duration_s = 0"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.max_children = 11; }).find("max_children = 11"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.max_children = 0; }).find("max_children = 0"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) {
              o.lateral_offsets_lanes.clear();
            }).find("lateral_offsets_lanes is empty"),
            std::string::npos);
  EXPECT_NE(
      message([](auto& o) { o.accelerations_mps2[1] = NAN; }).find("accelerations_mps2[1] = nan"),
      std::string::npos);
  EXPECT_NE(
      message([](auto& o) { o.heading_offsets_rad = {2.0}; }).find("heading_offsets_rad[0] = 2"),
      std::string::npos);
  EXPECT_NE(message([](auto& o) { o.hard_brake_mps2 = INFINITY; }).find("hard_brake_mps2 = inf"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.limits.max_speed_mps = -1.0; }).find("limits.max_speed_mps"),
            std::string::npos);
  EXPECT_NE(
      message([](auto& o) { o.speed_limit_margin_mps = -1.0; }).find("speed_limit_margin_mps = -1"),
      std::string::npos);
  EXPECT_NE(message([](auto& o) {
              o.cost.collision_sharpness = -4.0;
            }).find("cost.collision_sharpness = -4"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.cost.w_lane = NAN; }).find("cost.w_lane = nan"),
            std::string::npos);
  TreePlannerOptions no_brake;
  no_brake.hard_brake_mps2.reset();
  EXPECT_EQ(no_brake.Validate(), "");
  TreePlannerOptions bad;
  bad.max_children = 12;
  EXPECT_THROW(TreePlanner{bad}, InvalidInput);
}

TEST(TreePlannerTest, RejectsMalformedProblemsAndPredictions) {
  World w(2, 0, 0.0, 10.0);
  w.AddHuman({30.0, 0.0, 0.0, 10.0}, kCar);
  const ConstantVelocityPredictor cv;
  const TreePlanner planner;
  const auto error_of = [&](const PlanningProblem& p, const Predictor& predictor) {
    try {
      planner.Plan(p, predictor);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlanningProblem p = w.Problem();
  p.scene = nullptr;
  EXPECT_NE(error_of(p, cv).find("scene is null"), std::string::npos);
  p = w.Problem();
  p.reference = nullptr;
  EXPECT_NE(error_of(p, cv).find("reference"), std::string::npos);
  p = w.Problem();
  p.lane_width_m = 0.0;
  EXPECT_NE(error_of(p, cv).find("lane_width_m = 0"), std::string::npos);
  p = w.Problem();
  p.speed_limit_mps = -3.0;
  EXPECT_NE(error_of(p, cv).find("speed_limit_mps = -3"), std::string::npos);
  TreePlannerOptions odd;
  odd.stage_duration_s = 1.55;
  try {
    TreePlanner(odd).Plan(w.Problem(), cv);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("stage_duration_s = 1.55"), std::string::npos);
  }
  // A predictor that forgets a mode's probability mass.
  const FixedFuturesPredictor short_mass(
      {std::vector<std::vector<Point2>>(1, std::vector<Point2>(kH, Point2{30.0, 0.0}))}, {0.5});
  EXPECT_NE(error_of(w.Problem(), short_mass).find("predictor \"fixed\""), std::string::npos);
}

TEST(TreePlannerTest, TimesAFullTreeWithFifteenHumansAndThreeModes) {
  World w(3, 1, 0.0, 20.0);
  for (int i = 0; i < 15; ++i) {
    const int lane = i % 3;
    w.AddHuman({-60.0 + 12.0 * i, lane * kLaneWidth, 0.0, 12.0 + (i % 4)}, kCar);
  }
  const DriftPredictor predictor;
  const TreePlanner planner = FullGridPlanner();
  PlanResult r = planner.Plan(w.Problem(), predictor);  // warm-up
  ASSERT_EQ(r.num_candidates, 100);
  ASSERT_EQ(r.prediction.num_modes, 3);
  ASSERT_EQ(r.prediction.num_humans, 15);
  const int reps = 10;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) r = planner.Plan(w.Problem(), predictor);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      reps;
  RecordProperty("ms_per_plan", std::to_string(ms));
  std::printf("[ timing ] TreePlanner::Plan, 100 leaves, 15 humans, 3 modes: %.3f ms\n", ms);
  EXPECT_EQ(r.executed_mode_rewards.size(), 3u);
}

}  // namespace
}  // namespace hindsight
