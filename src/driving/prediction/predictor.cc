// Prediction shape helpers and the input / output checks every predictor
// shares.
#include "driving/prediction/predictor.h"

#include <cmath>

#include "core/error.h"

namespace hindsight {
namespace {

bool Finite(const State& s) {
  return std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.heading_rad) &&
         std::isfinite(s.speed_mps);
}

}  // namespace

void Prediction::Resize(int plans, int humans, int modes, int steps) {
  HINDSIGHT_CHECK(plans >= 0 && humans >= 0 && modes >= 0 && steps >= 0);
  num_plans = plans;
  num_humans = humans;
  num_modes = modes;
  horizon = steps;
  const std::size_t rows = static_cast<std::size_t>(plans) * humans * modes;
  probs.assign(rows, 0.0);
  positions.assign(rows * steps, Point2{});
}

void ValidatePredictInputs(const SceneSnapshot& scene, const EgoPlans& plans,
                           const std::string& who) {
  if (!(std::isfinite(scene.dt_s) && scene.dt_s > 0))
    ThrowInvalid("{}: scene.dt_s = {}: must be finite and > 0", who, scene.dt_s);
  if (plans.num_plans < 1)
    ThrowInvalid("{}: plans.num_plans = {}: must be >= 1", who, plans.num_plans);
  if (plans.horizon < 1) ThrowInvalid("{}: plans.horizon = {}: must be >= 1", who, plans.horizon);
  const std::size_t expected = static_cast<std::size_t>(plans.num_plans) * plans.horizon;
  if (plans.states.size() != expected)
    ThrowInvalid("{}: plans.states has {} rows: expected num_plans * horizon = {} * {} = {}", who,
                 plans.states.size(), plans.num_plans, plans.horizon, expected);
  for (std::size_t i = 0; i < plans.states.size(); ++i) {
    if (!Finite(plans.states[i]))
      ThrowInvalid("{}: plans.states[plan {}, row {}] is not finite", who, i / plans.horizon,
                   i % plans.horizon);
  }
  for (std::size_t a = 0; a < scene.humans.size(); ++a) {
    const AgentTrack& t = scene.humans[a];
    if (t.history.empty())
      ThrowInvalid("{}: scene.humans[{}] (\"{}\").history is empty", who, a, t.id);
    if (!t.observed.empty() && t.observed.size() != t.history.size())
      ThrowInvalid("{}: scene.humans[{}] (\"{}\").observed has {} rows, history {}", who, a, t.id,
                   t.observed.size(), t.history.size());
    if (!Finite(t.history.back()))
      ThrowInvalid("{}: scene.humans[{}] (\"{}\").history.back() is not finite", who, a, t.id);
  }
}

void ValidatePrediction(const Prediction& p, int plans, int humans, int horizon,
                        const std::string& who) {
  if (p.num_plans != plans)
    ThrowInvalid("{}: prediction num_plans = {}: expected {}", who, p.num_plans, plans);
  if (p.num_humans != humans)
    ThrowInvalid("{}: prediction num_humans = {}: expected {}", who, p.num_humans, humans);
  if (p.horizon != horizon)
    ThrowInvalid("{}: prediction horizon = {}: expected {}", who, p.horizon, horizon);
  if (p.num_modes < 1)
    ThrowInvalid("{}: prediction num_modes = {}: must be >= 1", who, p.num_modes);
  const std::size_t rows = static_cast<std::size_t>(plans) * humans * p.num_modes;
  if (p.probs.size() != rows)
    ThrowInvalid("{}: prediction probs has {} values: expected [B, A, K] = [{}, {}, {}] = {}", who,
                 p.probs.size(), plans, humans, p.num_modes, rows);
  if (p.positions.size() != rows * horizon)
    ThrowInvalid(
        "{}: prediction positions has {} rows: expected [B, A, K, H] = [{}, {}, {}, {}] = {}", who,
        p.positions.size(), plans, humans, p.num_modes, horizon, rows * horizon);
  for (int b = 0; b < plans; ++b) {
    for (int a = 0; a < humans; ++a) {
      double sum = 0.0;
      for (int k = 0; k < p.num_modes; ++k) {
        const double q = p.prob(b, a, k);
        if (!std::isfinite(q))
          ThrowInvalid("{}: prediction probs[plan {}, human {}, mode {}] = {}: must be finite", who,
                       b, a, k, q);
        if (q < 0)
          ThrowInvalid("{}: prediction probs[plan {}, human {}, mode {}] = {}: must be >= 0", who,
                       b, a, k, q);
        // Joint modes: mode k is one scenario of the whole scene.
        if (a > 0 && std::abs(q - p.prob(b, 0, k)) > 1e-9)
          ThrowInvalid(
              "{}: prediction probs[plan {}, human {}, mode {}] = {} differs from human 0's {}: "
              "modes must be joint (one probability per scenario)",
              who, b, a, k, q, p.prob(b, 0, k));
        for (int h = 0; h < horizon; ++h) {
          const Point2& x = p.at(b, a, k, h);
          if (!std::isfinite(x.x_m) || !std::isfinite(x.y_m))
            ThrowInvalid(
                "{}: prediction positions[plan {}, human {}, mode {}, row {}] = ({}, {}): must "
                "be finite",
                who, b, a, k, h, x.x_m, x.y_m);
        }
        sum += q;
      }
      if (std::abs(sum - 1.0) > 1e-6)
        ThrowInvalid("{}: prediction probs[plan {}, human {}, :] sum to {}: must sum to 1", who, b,
                     a, sum);
    }
  }
}

}  // namespace hindsight
