// The constant-velocity baseline predictor ("cv"): every human keeps its
// current heading and speed; the ego plans are ignored.
#pragma once

#include <string>

#include "driving/prediction/predictor.h"

namespace hindsight {

/// Writes the constant-velocity path of an agent at `now`: row h (h = 0 ..
/// horizon − 1) is now.position() + (h + 1) · dt_s · speed · (cos ψ, sin ψ),
/// the position at step + h + 1. `rows` must hold `horizon` points. A negative
/// speed moves the agent backwards along its heading.
void ConstantVelocityPath(const State& now, double dt_s, int horizon, Point2* rows);

/// K = 1 joint mode of probability 1 per plan: every human moves in a
/// straight line at its current speed (from history.back()); every plan of the
/// batch gets the same futures.
class ConstantVelocityPredictor final : public Predictor {
 public:
  std::string name() const override { return "cv"; }
  /// Throws InvalidInput when ValidatePredictInputs does.
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override;
};

}  // namespace hindsight
