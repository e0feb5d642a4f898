// Random traffic for the reward tests: M other agents driving along +x with
// unobserved steps, and K candidates fanning out from the ego, H steps each.
#pragma once

#include <random>
#include <vector>

#include "core/types.h"
#include "driving/reward/reward.h"

namespace hindsight::test {

struct RandomTrafficOptions {
  int horizon = 30, candidates = 20, others = 12;
  Point2 origin;                       ///< where the ego starts (and the traffic is placed)
  double lane_y = 4, lane_spread = 5;  ///< others' lateral offset: lane_y + lane_spread·u
  double other_heading = 0.1;          ///< others' heading noise, rad (·u)
  double candidate_heading = 0.05;     ///< candidates' heading noise, rad (·u)
  int unwrapped_every = 0;             ///< every n-th candidate's headings 2π higher (0: none)
};

struct RandomTraffic {
  std::vector<AgentFuture> others;
  std::vector<State> candidates;  ///< [K, H]
};

/// Draws one scene of traffic from `rng` (u uniform in [-1, 1)).
inline RandomTraffic DrawTraffic(std::mt19937_64& rng, const RandomTrafficOptions& o) {
  std::uniform_real_distribution<double> u(-1, 1);
  RandomTraffic t;
  const double ox = o.origin.x_m, oy = o.origin.y_m;
  for (int j = 0; j < o.others; ++j) {
    AgentFuture f;
    f.size = {4.5, 1.9};
    const double x0 = 40 * u(rng), y0 = o.lane_y + o.lane_spread * u(rng), v = 8 + 4 * u(rng);
    for (int h = 0; h < o.horizon; ++h) {
      f.states.push_back({ox + x0 + v * 0.1 * (h + 1), oy + y0, o.other_heading * u(rng), v});
      f.observed.push_back(rng() % 5 != 0);
    }
    t.others.push_back(f);
  }
  for (int k = 0; k < o.candidates; ++k) {
    const double lat = 3 * u(rng), v = 10 + 3 * u(rng);
    const double turn =
        o.unwrapped_every > 0 && k % o.unwrapped_every == 0 ? 2 * 3.14159265358979 : 0;
    for (int h = 0; h < o.horizon; ++h)
      t.candidates.push_back({ox + v * 0.1 * (h + 1), oy + lat * (h + 1) / o.horizon,
                              o.candidate_heading * u(rng) + turn, v});
  }
  return t;
}

}  // namespace hindsight::test
