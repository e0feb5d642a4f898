#include "driving/prediction/constant_velocity.h"

#include <algorithm>
#include <cmath>

namespace hindsight {

void ConstantVelocityPath(const State& now, double dt_s, int horizon, Point2* rows) {
  const double vx = now.speed_mps * std::cos(now.heading_rad);
  const double vy = now.speed_mps * std::sin(now.heading_rad);
  for (int h = 0; h < horizon; ++h) {
    const double t_s = (h + 1) * dt_s;
    rows[h] = Point2{now.x_m + vx * t_s, now.y_m + vy * t_s};
  }
}

Prediction ConstantVelocityPredictor::Predict(const SceneSnapshot& scene,
                                              const EgoPlans& plans) const {
  ValidatePredictInputs(scene, plans, name());
  const int humans = static_cast<int>(scene.humans.size());
  Prediction p;
  p.Resize(plans.num_plans, humans, 1, plans.horizon);
  for (int a = 0; a < humans; ++a) {
    // One path per human, shared by every plan (the ego is ignored).
    ConstantVelocityPath(scene.humans[a].history.back(), scene.dt_s, plans.horizon,
                         &p.positions[static_cast<std::size_t>(a) * plans.horizon]);
    for (int b = 1; b < plans.num_plans; ++b) {
      std::copy_n(&p.positions[static_cast<std::size_t>(a) * plans.horizon], plans.horizon,
                  &p.positions[(static_cast<std::size_t>(b) * humans + a) * plans.horizon]);
    }
  }
  for (double& q : p.probs) q = 1.0;
  return p;
}

}  // namespace hindsight
