#include "tracks/hardware_path.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "core/error.h"
#include "core/random.h"

namespace hindsight::tracks {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void ThrowIfInvalid(const Track& track) {
  if (std::string error = track.Validate(); !error.empty()) throw InvalidInput(error);
}

bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string HardwarePathOptions::Validate() const {
  if (!(input_rate_hz > 0.0) || !std::isfinite(input_rate_hz))
    return fmt::format("input_rate_hz = {}: must be a finite number > 0", input_rate_hz);
  if (upsampling != Interpolation::kNone && upsampling != Interpolation::kLinear)
    return fmt::format("upsampling = {}: not an Interpolation", static_cast<int>(upsampling));
  if (!FiniteNonNegative(noise_stddev_m))
    return fmt::format("noise_stddev_m = {}: must be a finite number >= 0", noise_stddev_m);
  if (sma_window < 1 || sma_window % 2 == 0)
    return fmt::format("sma_window = {}: must be an odd number >= 1 (a centred window)",
                       sma_window);
  if (!(action_rate_hz > 0.0) || !std::isfinite(action_rate_hz) || action_rate_hz > input_rate_hz)
    return fmt::format("action_rate_hz = {}: must be a finite number in (0, input_rate_hz = {}]",
                       action_rate_hz, input_rate_hz);
  if (!FiniteNonNegative(stationary_step_m))
    return fmt::format("stationary_step_m = {}: must be a finite number >= 0", stationary_step_m);
  return "";
}

Track AddPositionNoise(const Track& track, double stddev_m, std::uint64_t seed) {
  if (!FiniteNonNegative(stddev_m))
    ThrowInvalid("noise_stddev_m = {}: must be a finite number >= 0", stddev_m);
  ThrowIfInvalid(track);
  Track out = track;
  if (stddev_m == 0.0) return out;
  Rng rng(seed);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out.observed[i]) continue;
    out.position_m[i].x_m += rng.Normal(0.0, stddev_m);
    out.position_m[i].y_m += rng.Normal(0.0, stddev_m);
  }
  return out;
}

Track MovingAverage(const Track& track, int window) {
  if (window < 1 || window % 2 == 0)
    ThrowInvalid("sma_window = {}: must be an odd number >= 1 (a centred window)", window);
  ThrowIfInvalid(track);
  Track out = track;
  out.heading_rad.clear();
  out.speed_mps.clear();
  const std::size_t n = track.size();
  const auto half = static_cast<std::size_t>(window / 2);
  std::size_t a = 0;
  while (a < n) {
    if (!track.observed[a]) {
      ++a;
      continue;
    }
    std::size_t b = a;  // [a, b] is a run of observed samples
    while (b + 1 < n && track.observed[b + 1]) ++b;
    for (std::size_t j = a; j <= b; ++j) {
      const std::size_t d = std::min({j - a, b - j, half});
      double sx = 0.0;
      double sy = 0.0;
      bool interpolated = false;
      for (std::size_t i = j - d; i <= j + d; ++i) {
        sx += track.position_m[i].x_m;
        sy += track.position_m[i].y_m;
        interpolated = interpolated || track.interpolated[i];
      }
      const auto count = static_cast<double>(2 * d + 1);
      out.position_m[j] = {sx / count, sy / count};
      out.interpolated[j] = interpolated;
    }
    a = b + 1;
  }
  return out;
}

std::vector<HeadingAction> HeadingsBetween(const Track& positions, double stationary_step_m) {
  if (!FiniteNonNegative(stationary_step_m))
    ThrowInvalid("stationary_step_m = {}: must be a finite number >= 0", stationary_step_m);
  ThrowIfInvalid(positions);
  const std::size_t n = positions.size();
  std::vector<HeadingAction> actions(n > 0 ? n - 1 : 0);
  for (std::size_t k = 0; k < actions.size(); ++k) {
    HeadingAction& a = actions[k];
    a.heading_rad = kNaN;
    a.step_m = kNaN;
    if (!positions.observed[k] || !positions.observed[k + 1]) continue;
    const Point2& p = positions.position_m[k];
    const Point2& q = positions.position_m[k + 1];
    const double dx = q.x_m - p.x_m;
    const double dy = q.y_m - p.y_m;
    a.step_m = std::hypot(dx, dy);
    a.interpolated = positions.interpolated[k] || positions.interpolated[k + 1];
    a.stationary = a.step_m < stationary_step_m;
    a.defined = !a.stationary;
    if (a.defined) a.heading_rad = WrapAngle(std::atan2(dy, dx));
  }
  // Stationary steps: within each run of actions with both ends observed, carry
  // the previous moving heading forward, then the first one backward.
  std::size_t a = 0;
  while (a < actions.size()) {
    if (std::isnan(actions[a].step_m)) {
      ++a;
      continue;
    }
    std::size_t b = a;  // [a, b]: a run of actions with both ends observed
    while (b + 1 < actions.size() && !std::isnan(actions[b + 1].step_m)) ++b;
    double carried = kNaN;
    for (std::size_t k = a; k <= b; ++k) {
      if (!actions[k].stationary) {
        carried = actions[k].heading_rad;
      } else if (!std::isnan(carried)) {
        actions[k].heading_rad = carried;
        actions[k].defined = true;
      }
    }
    carried = kNaN;
    for (std::size_t k = b + 1; k-- > a;) {
      if (!actions[k].stationary) {
        carried = actions[k].heading_rad;
      } else if (!actions[k].defined && !std::isnan(carried)) {
        actions[k].heading_rad = carried;
        actions[k].defined = true;
      }
    }
    a = b + 1;
  }
  return actions;
}

HumanPath RunHardwarePath(const Track& recorded, const HardwarePathOptions& options) {
  if (std::string error = options.Validate(); !error.empty())
    ThrowInvalid("hardware path: {}", error);
  const Track input = Resample(recorded, {options.input_rate_hz, options.upsampling});
  const Track noisy = AddPositionNoise(input, options.noise_stddev_m, options.noise_seed);
  const Track smoothed = MovingAverage(noisy, options.sma_window);
  HumanPath path;
  path.positions = Resample(smoothed, {options.action_rate_hz, Interpolation::kNone});
  path.actions = HeadingsBetween(path.positions, options.stationary_step_m);
  return path;
}

}  // namespace hindsight::tracks
