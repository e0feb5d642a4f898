// A test agent driving along +x at constant speed, for the predictor tests.
#pragma once

#include <string>

#include "driving/prediction/predictor.h"

namespace hindsight::testing {

/// `rows` rows at dt 0.1 s ending now at (x_m, y_m), heading 0, every row
/// observed; a 4.5 m x 1.9 m box.
inline AgentTrack DrivingTrack(const std::string& id, double x_m, double y_m, double speed_mps,
                               int rows, int agent = -1) {
  AgentTrack t;
  t.agent = agent;
  t.id = id;
  t.size = BoxSize{4.5, 1.9};
  for (int r = rows - 1; r >= 0; --r)
    t.history.push_back(State{x_m - speed_mps * 0.1 * r, y_m, 0.0, speed_mps});
  t.observed.assign(t.history.size(), 1);
  return t;
}

}  // namespace hindsight::testing
