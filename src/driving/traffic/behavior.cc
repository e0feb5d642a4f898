// The named behavior distributions of the drivers (see traffic.h).
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/traffic/traffic.h"

namespace hindsight {
namespace {

// One mixture component: every number a uniform range [lo, hi] (lo == hi for
// a constant), every flag a probability of being true.
struct Range {
  double lo = 0.0, hi = 0.0;
  double mean() const { return 0.5 * (lo + hi); }
};
struct Component {
  const char* style;
  double weight;
  Range speed_factor;  // desired speed / speed limit
  Range max_accel_mps2, comfort_decel_mps2, time_gap_s, min_gap_m;
  Range politeness, gain_threshold_mps2, safe_braking_mps2;
  Range lane_change_duration_s, critical_gap_s, reaction_gap_s;
  double p_ignores_ego;
  double p_no_lane_changes;
};

// docs/method.md §2 defaults with modest spread.
constexpr Component kSource{"normal",   1.0,        {0.9, 1.1}, {2.5, 3.5}, {4.5, 5.5},
                            {1.2, 1.8}, {4.0, 6.0}, {0.0, 0.0}, {0.2, 0.2}, {1.5, 2.5},
                            {2.5, 3.5}, {3.5, 4.5}, {0.0, 0.0}, 0.0,        0.0};
constexpr Component kHesitant{"hesitant", 0.3,        {0.7, 0.9}, {1.5, 2.5}, {3.0, 4.0},
                              {2.0, 3.0}, {5.0, 7.0}, {0.2, 0.5}, {0.5, 0.5}, {1.5, 1.5},
                              {4.0, 5.0}, {6.0, 8.0}, {1.0, 2.5}, 0.0,        0.3};
constexpr Component kAggressive{"aggressive", 0.3,        {1.1, 1.3},   {3.5, 4.5},  {6.0, 7.0},
                                {0.5, 0.9},   {1.5, 2.5}, {-0.3, -0.3}, {0.0, 0.05}, {5.0, 7.0},
                                {1.5, 2.2},   {1.5, 2.5}, {0.0, 0.0},   0.4,         0.0};
constexpr Component kNormalShifted{"normal",   0.4,        {0.8, 1.2}, {2.5, 3.5}, {4.5, 5.5},
                                   {1.2, 1.8}, {4.0, 6.0}, {0.0, 0.0}, {0.2, 0.2}, {1.5, 2.5},
                                   {2.5, 3.5}, {3.5, 4.5}, {0.0, 0.0}, 0.1,        0.0};

// deployment-hard: the deployment mixture pushed further from the source
// (the case study's harder shift, docs/casestudy.md): more aggressive drivers,
// who cut in closer, accept smaller gaps and ignore the robot more often.
constexpr Component kHesitantHard{"hesitant", 0.2,        {0.7, 0.9}, {1.5, 2.5}, {3.0, 4.0},
                                  {2.0, 3.0}, {5.0, 7.0}, {0.2, 0.5}, {0.5, 0.5}, {1.5, 1.5},
                                  {4.0, 5.0}, {6.0, 8.0}, {1.0, 2.5}, 0.0,        0.3};
constexpr Component kReckless{"aggressive", 0.6,        {1.15, 1.35}, {4.0, 5.0},  {6.5, 7.5},
                              {0.4, 0.7},   {1.0, 2.0}, {-0.5, -0.5}, {0.0, 0.02}, {6.0, 8.0},
                              {1.2, 1.8},   {1.0, 1.8}, {0.0, 0.0},   0.7,         0.0};
constexpr Component kNormalHard{"normal",   0.2,        {0.8, 1.2}, {2.5, 3.5}, {4.5, 5.5},
                                {1.2, 1.8}, {4.0, 6.0}, {0.0, 0.0}, {0.2, 0.2}, {1.5, 2.5},
                                {2.5, 3.5}, {3.5, 4.5}, {0.0, 0.0}, 0.2,        0.0};

std::vector<Component> Components(const std::string& name) {
  if (name == "source") return {kSource};
  if (name == "deployment-hard") return {kHesitantHard, kReckless, kNormalHard};
  HINDSIGHT_CHECK(name == "deployment");
  return {kHesitant, kAggressive, kNormalShifted};
}

void CheckSpeedLimit(double speed_limit_mps) {
  if (!(std::isfinite(speed_limit_mps) && speed_limit_mps > 0))
    ThrowInvalid("behavior distribution: speed_limit_mps = {}: must be finite and > 0",
                 speed_limit_mps);
}

// A driver from per-field values `pick(range)` and flags `flag(probability)`.
template <typename Pick, typename Flag>
DriverParams Make(const Component& c, double speed_limit_mps, Pick pick, Flag flag) {
  DriverParams d;
  d.style = c.style;
  d.idm.desired_speed_mps = speed_limit_mps * pick(c.speed_factor);
  d.idm.max_accel_mps2 = pick(c.max_accel_mps2);
  d.idm.comfort_decel_mps2 = pick(c.comfort_decel_mps2);
  d.idm.time_gap_s = pick(c.time_gap_s);
  d.idm.min_gap_m = pick(c.min_gap_m);
  d.idm.exponent = 4.0;
  d.mobil.politeness = pick(c.politeness);
  d.mobil.gain_threshold_mps2 = pick(c.gain_threshold_mps2);
  d.mobil.safe_braking_mps2 = pick(c.safe_braking_mps2);
  d.mobil.right_bias_mps2 = 0.0;
  d.lane_change_duration_s = pick(c.lane_change_duration_s);
  d.critical_gap_s = pick(c.critical_gap_s);
  d.reaction_gap_s = pick(c.reaction_gap_s);
  d.reacts_to_ego = !flag(c.p_ignores_ego);
  d.may_change_lanes = !flag(c.p_no_lane_changes);
  d.stopped = false;
  return d;
}

}  // namespace

BehaviorDistribution BehaviorDistribution::Named(const std::string& name) {
  for (const std::string& known : Names())
    if (name == known) return BehaviorDistribution(name);
  ThrowInvalid("behavior distribution \"{}\": unknown (known: source, deployment, deployment-hard)",
               name);
}

std::vector<std::string> BehaviorDistribution::Names() {
  return {"source", "deployment", "deployment-hard"};
}

DriverParams BehaviorDistribution::Sample(Rng& rng, double speed_limit_mps) const {
  CheckSpeedLimit(speed_limit_mps);
  const std::vector<Component> components = Components(name_);
  // The component: one uniform draw against the cumulative weights.
  std::size_t k = 0;
  if (components.size() > 1) {
    const double u = rng.Uniform();
    double cumulative = 0.0;
    for (k = 0; k + 1 < components.size(); ++k) {
      cumulative += components[k].weight;
      if (u < cumulative) break;
    }
  }
  // Fields in a fixed order (Make's), each one draw; constants draw too, so
  // the stream layout does not depend on the ranges.
  return Make(
      components[k], speed_limit_mps, [&](const Range& r) { return rng.Uniform(r.lo, r.hi); },
      [&](double p) { return rng.Bernoulli(p); });
}

DriverParams BehaviorDistribution::Nominal(double speed_limit_mps) const {
  CheckSpeedLimit(speed_limit_mps);
  const std::vector<Component> components = Components(name_);
  if (components.size() == 1) {
    DriverParams d = Make(
        components[0], speed_limit_mps, [](const Range& r) { return r.mean(); },
        [](double p) { return p > 0.5; });
    d.style = "nominal";
    return d;
  }
  // Mixture: weighted means of every number, the majority of every flag.
  auto mean = [&](Range Component::*field) {
    double m = 0.0;
    for (const Component& c : components) m += c.weight * (c.*field).mean();
    return m;
  };
  auto majority = [&](double Component::*field) {
    double m = 0.0;
    for (const Component& c : components) m += c.weight * c.*field;
    return m > 0.5;
  };
  Component avg = components[0];
  avg.speed_factor = {mean(&Component::speed_factor), mean(&Component::speed_factor)};
  for (Range Component::*f :
       {&Component::max_accel_mps2, &Component::comfort_decel_mps2, &Component::time_gap_s,
        &Component::min_gap_m, &Component::politeness, &Component::gain_threshold_mps2,
        &Component::safe_braking_mps2, &Component::lane_change_duration_s,
        &Component::critical_gap_s, &Component::reaction_gap_s}) {
    const double m = mean(f);
    avg.*f = {m, m};
  }
  avg.p_ignores_ego = majority(&Component::p_ignores_ego) ? 1.0 : 0.0;
  avg.p_no_lane_changes = majority(&Component::p_no_lane_changes) ? 1.0 : 0.0;
  DriverParams d = Make(
      avg, speed_limit_mps, [](const Range& r) { return r.mean(); },
      [](double p) { return p > 0.5; });
  d.style = "nominal";
  return d;
}

}  // namespace hindsight
