#include "tracks/resample.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "core/error.h"

namespace hindsight::tracks {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Tolerance, in source samples, of "on a source frame" and "exactly half-way".
constexpr double kIndexTolerance = 1e-9;

bool IsUpsampling(const Track& track, double rate_hz) {
  return track.frame_rate_hz < rate_hz * (1.0 - 1e-12);
}

}  // namespace

std::string_view ToString(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::kNone:
      return "none";
    case Interpolation::kLinear:
      return "linear";
  }
  return "unknown";
}

Interpolation ParseInterpolation(std::string_view name) {
  if (name == "none") return Interpolation::kNone;
  if (name == "linear") return Interpolation::kLinear;
  ThrowInvalid("interpolation = \"{}\": expected \"none\" or \"linear\"", name);
}

std::string ResampleOptions::Validate() const {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    return fmt::format("rate_hz = {}: must be a finite number > 0", rate_hz);
  if (upsampling != Interpolation::kNone && upsampling != Interpolation::kLinear)
    return fmt::format("upsampling = {}: not an Interpolation", static_cast<int>(upsampling));
  return "";
}

double NearestFrameMaxErrorS(double source_rate_hz) { return 0.5 / source_rate_hz; }

std::string ResampleRefusal(const Track& track, const ResampleOptions& options) {
  if (!IsUpsampling(track, options.rate_hz) || options.upsampling == Interpolation::kLinear)
    return "";
  return fmt::format(
      "{} is recorded at {} Hz, slower than the {} Hz target: nearest frames would hold each "
      "position for {:.1f} samples (a stop-and-go walk) and interpolation invents positions "
      "nobody observed, so neither is done silently; set upsampling = Interpolation::kLinear "
      "(\"linear\") to interpolate linearly between observed samples (marked "
      "interpolated, never across a gap)",
      track.Describe(), track.frame_rate_hz, options.rate_hz,
      options.rate_hz / track.frame_rate_hz);
}

Track Resample(const Track& track, const ResampleOptions& options) {
  if (std::string error = options.Validate(); !error.empty()) ThrowInvalid("resample: {}", error);
  if (std::string error = track.Validate(); !error.empty()) throw InvalidInput(error);
  if (std::string refusal = ResampleRefusal(track, options); !refusal.empty())
    throw InvalidInput(refusal);

  const std::size_t n = track.size();
  const double ratio = track.frame_rate_hz / options.rate_hz;  // source samples per output sample
  const double last_x = static_cast<double>(n - 1);
  const auto n_out = static_cast<std::size_t>(std::floor(last_x / ratio + kIndexTolerance)) + 1;
  const bool upsampling = IsUpsampling(track, options.rate_hz);
  const bool has_heading = !track.heading_rad.empty();
  const bool has_speed = !track.speed_mps.empty();

  Track out;
  out.id = track.id;
  out.source_file = track.source_file;
  out.source = track.source;
  out.frame_rate_hz = options.rate_hz;
  out.time_s.resize(n_out);
  out.position_m.assign(n_out, Point2{kNaN, kNaN});
  out.observed.assign(n_out, false);
  out.interpolated.assign(n_out, false);
  if (has_heading) out.heading_rad.assign(n_out, kNaN);
  if (has_speed) out.speed_mps.assign(n_out, kNaN);

  auto copy = [&](std::size_t k, std::size_t i) {
    if (!track.observed[i]) return;
    out.position_m[k] = track.position_m[i];
    out.observed[k] = true;
    out.interpolated[k] = track.interpolated[i];
    if (has_heading) out.heading_rad[k] = track.heading_rad[i];
    if (has_speed) out.speed_mps[k] = track.speed_mps[i];
  };

  for (std::size_t k = 0; k < n_out; ++k) {
    out.time_s[k] = track.time_s[0] + static_cast<double>(k) / options.rate_hz;
    const double x = std::min(static_cast<double>(k) * ratio, last_x);
    if (!upsampling) {
      // Nearest frame; an exact half (to kIndexTolerance) goes to the earlier one.
      const double nearest = std::ceil(x - 0.5 - kIndexTolerance);
      copy(k, static_cast<std::size_t>(std::clamp(nearest, 0.0, last_x)));
      continue;
    }
    const double floor_x = std::floor(x + kIndexTolerance);
    const auto i = static_cast<std::size_t>(std::min(floor_x, last_x));
    const double f = x - static_cast<double>(i);
    if (f <= kIndexTolerance || i + 1 >= n) {
      copy(k, i);
      continue;
    }
    if (!track.observed[i] || !track.observed[i + 1]) continue;  // never across a gap
    const Point2& a = track.position_m[i];
    const Point2& b = track.position_m[i + 1];
    out.position_m[k] = {(1.0 - f) * a.x_m + f * b.x_m, (1.0 - f) * a.y_m + f * b.y_m};
    out.observed[k] = true;
    out.interpolated[k] = true;
    if (has_heading) {
      const double h0 = track.heading_rad[i];
      out.heading_rad[k] = WrapAngle(h0 + f * WrapAngle(track.heading_rad[i + 1] - h0));
    }
    if (has_speed) out.speed_mps[k] = (1.0 - f) * track.speed_mps[i] + f * track.speed_mps[i + 1];
  }
  // Drop trailing unobserved samples (the first one is the source's first).
  std::size_t keep = n_out;
  while (keep > 1 && !out.observed[keep - 1]) --keep;
  out.time_s.resize(keep);
  out.position_m.resize(keep);
  out.observed.resize(keep);
  out.interpolated.resize(keep);
  if (has_heading) out.heading_rad.resize(keep);
  if (has_speed) out.speed_mps.resize(keep);
  HINDSIGHT_CHECK(out.Validate().empty());
  return out;
}

}  // namespace hindsight::tracks
