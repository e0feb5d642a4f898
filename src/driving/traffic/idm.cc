// IDM, MOBIL and the validation of driver parameters.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>

#include "driving/traffic/traffic.h"

namespace hindsight {
namespace {

// "" when lo <= v (or lo < v when strict) and v is finite.
std::string CheckAtLeast(const char* field, double v, double lo, bool strict) {
  const bool ok = std::isfinite(v) && (strict ? v > lo : v >= lo);
  if (ok) return "";
  return fmt::format("{} = {}: must be finite and {} {}", field, v, strict ? ">" : ">=", lo);
}

}  // namespace

std::string IdmParams::Validate() const {
  for (std::string e : {CheckAtLeast("desired_speed_mps", desired_speed_mps, 0, true),
                        CheckAtLeast("max_accel_mps2", max_accel_mps2, 0, true),
                        CheckAtLeast("comfort_decel_mps2", comfort_decel_mps2, 0, true),
                        CheckAtLeast("time_gap_s", time_gap_s, 0, false),
                        CheckAtLeast("min_gap_m", min_gap_m, 0, false),
                        CheckAtLeast("exponent", exponent, 0, true)}) {
    if (!e.empty()) return "idm." + e;
  }
  return "";
}

std::string MobilParams::Validate() const {
  if (!std::isfinite(politeness))
    return fmt::format("mobil.politeness = {}: must be finite", politeness);
  for (std::string e : {CheckAtLeast("gain_threshold_mps2", gain_threshold_mps2, 0, false),
                        CheckAtLeast("safe_braking_mps2", safe_braking_mps2, 0, true),
                        CheckAtLeast("right_bias_mps2", right_bias_mps2, 0, false)}) {
    if (!e.empty()) return "mobil." + e;
  }
  return "";
}

std::string DriverParams::Validate() const {
  if (std::string e = idm.Validate(); !e.empty()) return e;
  if (std::string e = mobil.Validate(); !e.empty()) return e;
  for (std::string e : {CheckAtLeast("lane_change_duration_s", lane_change_duration_s, 0, true),
                        CheckAtLeast("critical_gap_s", critical_gap_s, 0, false),
                        CheckAtLeast("reaction_gap_s", reaction_gap_s, 0, false)}) {
    if (!e.empty()) return e;
  }
  return "";
}

std::string TrafficOptions::Validate() const {
  for (std::string e : {CheckAtLeast("lookahead_m", lookahead_m, 0, true),
                        CheckAtLeast("mobil_period_s", mobil_period_s, 0, true),
                        CheckAtLeast("max_brake_mps2", max_brake_mps2, 0, true)}) {
    if (!e.empty()) return e;
  }
  if (std::isinf(priority_axis_rad))
    return fmt::format("priority_axis_rad = {}: must be finite or NaN (none)", priority_axis_rad);
  return "";
}

double IdmAcceleration(const IdmParams& p, double v_mps, double v_lead_mps, double gap_m,
                       double max_brake_mps2) {
  if (!(gap_m > 0)) return -max_brake_mps2;
  const double v = v_mps > 0 ? v_mps : 0.0;
  const double ratio = v / p.desired_speed_mps;
  // (v/v0)^δ; δ = 4 (the default) without pow.
  const double free_term =
      p.exponent == 4.0 ? (ratio * ratio) * (ratio * ratio) : std::pow(ratio, p.exponent);
  double interaction = 0.0;
  if (std::isfinite(gap_m)) {
    const double dv = v - v_lead_mps;
    const double dynamic =
        v * p.time_gap_s + v * dv / (2.0 * std::sqrt(p.max_accel_mps2 * p.comfort_decel_mps2));
    const double s_star = p.min_gap_m + (dynamic > 0 ? dynamic : 0.0);
    const double q = s_star / gap_m;
    interaction = q * q;
  }
  const double a = p.max_accel_mps2 * (1.0 - free_term - interaction);
  if (a < -max_brake_mps2) return -max_brake_mps2;
  if (a > p.max_accel_mps2) return p.max_accel_mps2;
  return a;
}

MobilDecision EvaluateMobil(const MobilParams& p, const MobilInputs& in) {
  MobilDecision d;
  d.safe = in.new_follower_after >= -p.safe_braking_mps2;
  d.incentive_mps2 = (in.me_after - in.me_now) +
                     p.politeness * ((in.new_follower_after - in.new_follower_now) +
                                     (in.old_follower_after - in.old_follower_now)) +
                     in.bias_mps2 - p.gain_threshold_mps2;
  d.change = d.safe && d.incentive_mps2 > 0;
  return d;
}

}  // namespace hindsight
