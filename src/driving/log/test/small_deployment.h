// A small valid Deployment built in code, for the tests of every module that
// reads logs (log, io, ...). Header-only test helper.
#pragma once

#include <cmath>
#include <string>

#include "driving/log/deployment.h"

namespace hindsight::testing {

/// One scene: ego at 10 m/s along +x in lane l0, human a1 ahead of it in l0,
/// pedestrian a2 in l1 with one unobserved row (step 3); 20 steps at
/// dt_s = 0.1; 2 replans (steps 2 and 10) with K = 3 candidates of H = 5 rows;
/// predictions with 2 modes for a1 at both replans, predicted_rewards at the
/// first only. Values are not round numbers, so the shortest round-trip
/// printing of doubles is exercised.
inline Deployment SmallDeployment(const std::string& scene = "small-0001") {
  Deployment d;
  d.scene = scene;
  d.dt_s = 0.1;
  d.seed = 7;
  d.map.lanes.push_back(
      {"l0", {{0, 0}, {50, 0}, {100, 0.25}}, 3.6, "l1", std::nullopt, {"l1"}, 13.9});
  d.map.lanes.push_back({"l1", {{0, 3.6}, {100, 3.6}}, 3.5, std::nullopt, "l0", {}, std::nullopt});
  constexpr int kSteps = 20;
  Agent ego{"ego", "vehicle", {4.5, 1.9}, true, {}, {}};
  Agent a1{"a1", "vehicle", {4.2, 1.8}, false, {}, {}};
  Agent a2{"a2", "pedestrian", {0.6, 0.6}, false, {}, {}};
  for (int t = 0; t < kSteps; ++t) {
    ego.rows.push_back({1.0 * t, 0.01 * std::sin(0.3 * t), 0.001 * t, 10.0 + 0.05 * t});
    ego.observed.push_back(1);
    a1.rows.push_back({20.0 + 0.7 * t, 0.1, 0.0, 7.0});
    a1.observed.push_back(1);
    const bool seen = t != 3;
    a2.rows.push_back(seen ? State{30.0, 3.6 + 0.13 * t, 1.5707963267948966, 1.3} : State{});
    a2.observed.push_back(seen ? 1 : 0);
  }
  d.agents = {ego, a1, a2};
  d.reward = {"tpp", {{"w_collision", 10.0}, {"w_lane", 1.0}, {"w_progress", 0.3}}};
  for (int step : {2, 10}) {
    Replan r;
    r.step = step;
    r.num_candidates = 3;
    r.horizon = 5;
    for (int k = 0; k < r.num_candidates; ++k)
      for (int h = 1; h <= r.horizon; ++h)
        r.candidates.push_back(
            {step + (1.0 + 0.1 * k) * h, 0.3 * (k - 1) * h / 5.0, 0.02 * (k - 1), 10.0 + 0.1 * k});
    r.executed = step == 2 ? 1 : 2;
    HumanPrediction p;
    p.agent = 1;
    p.num_modes = 2;
    p.horizon = r.horizon;
    p.probs = {0.7, 0.3};
    for (int m = 0; m < p.num_modes; ++m)
      for (int h = 1; h <= p.horizon; ++h)
        p.modes.push_back({20.0 + 0.7 * (step + h) - 0.2 * m * h, 0.1 + 0.05 * m * h});
    r.predictions.push_back(p);
    if (step == 2) r.predicted_rewards = std::vector<double>{-0.125, -0.3, 0.1 / 3.0};
    d.replans.push_back(r);
  }
  return d;
}

}  // namespace hindsight::testing
