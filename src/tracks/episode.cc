#include "tracks/episode.h"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>

#include "core/error.h"

namespace hindsight::tracks {

Point2 RigidTransform2::Apply(Point2 p) const {
  const double c = std::cos(rotation_rad);
  const double s = std::sin(rotation_rad);
  return {c * p.x_m - s * p.y_m + translation_m.x_m, s * p.x_m + c * p.y_m + translation_m.y_m};
}

double RigidTransform2::ApplyToHeading(double heading_rad) const {
  return WrapAngle(heading_rad + rotation_rad);
}

RigidTransform2 RigidTransform2::Aligning(Point2 from_position, double from_heading_rad,
                                          Point2 to_position, double to_heading_rad) {
  RigidTransform2 t;
  t.rotation_rad = WrapAngle(to_heading_rad - from_heading_rad);
  const Point2 rotated = t.Apply(from_position);
  t.translation_m = {to_position.x_m - rotated.x_m, to_position.y_m - rotated.y_m};
  return t;
}

std::string EpisodeOptions::Validate() const {
  if (num_actions < 1) return fmt::format("num_actions = {}: must be >= 1", num_actions);
  if (history_actions < 1)
    return fmt::format("history_actions = {}: must be >= 1 (the history fixes the direction)",
                       history_actions);
  if (stride_actions < 1) return fmt::format("stride_actions = {}: must be >= 1", stride_actions);
  if (!std::isfinite(min_history_displacement_m) || min_history_displacement_m < 0.0)
    return fmt::format("min_history_displacement_m = {}: must be a finite number >= 0",
                       min_history_displacement_m);
  return "";
}

std::vector<Episode> SplitEpisodes(const HumanPath& path, const EpisodeOptions& options,
                                   const SceneAnchor& anchor) {
  if (std::string error = options.Validate(); !error.empty()) ThrowInvalid("episodes: {}", error);
  const Track& p = path.positions;
  if (std::string error = p.Validate(); !error.empty()) throw InvalidInput(error);
  if (path.actions.size() + 1 != p.size())
    ThrowInvalid("{}: {} positions but {} actions: expected {}", p.Describe(), p.size(),
                 path.actions.size(), p.size() - 1);
  const std::size_t h = static_cast<std::size_t>(options.history_actions);
  const std::size_t n = static_cast<std::size_t>(options.num_actions);
  std::vector<Episode> episodes;
  std::size_t s = h;
  while (s + n < p.size()) {
    bool ok = true;
    for (std::size_t i = s - h; ok && i <= s + n; ++i)
      ok = p.observed[i] && (options.allow_interpolated || !p.interpolated[i]);
    for (std::size_t k = s - h; ok && k < s + n; ++k) ok = path.actions[k].defined;
    const Point2 from = p.position_m[s - h];
    const Point2 start = p.position_m[s];
    const double dx = start.x_m - from.x_m;
    const double dy = start.y_m - from.y_m;
    if (ok) ok = std::hypot(dx, dy) >= options.min_history_displacement_m;
    if (!ok) {
      ++s;
      continue;
    }
    Episode e;
    e.track_id = p.id;
    e.source_file = p.source_file;
    e.source = p.source;
    e.start_index = static_cast<int>(s);
    e.start_time_s = p.time_s[s];
    e.initial_direction_rad = WrapAngle(std::atan2(dy, dx));
    e.to_scene = RigidTransform2::Aligning(start, e.initial_direction_rad, anchor.human_start_m,
                                           anchor.straight_heading_rad);
    for (std::size_t i = s - h; i <= s + n; ++i) {
      const Point2 q = e.to_scene.Apply(p.position_m[i]);
      if (i <= s) e.history_positions_m.push_back(q);
      if (i >= s) e.positions_m.push_back(q);
      e.interpolated = e.interpolated || p.interpolated[i];
    }
    // The start is the anchor exactly (not up to rounding of the rotation).
    e.history_positions_m.back() = anchor.human_start_m;
    e.positions_m.front() = anchor.human_start_m;
    for (std::size_t k = s - h; k < s + n; ++k) {
      const HeadingAction& a = path.actions[k];
      const double heading = e.to_scene.ApplyToHeading(a.heading_rad);
      if (k < s) {
        e.history_headings_rad.push_back(heading);
        continue;
      }
      e.headings_rad.push_back(heading);
      e.steps_m.push_back(a.step_m);
      e.stationary.push_back(a.stationary);
      e.num_stationary += a.stationary ? 1 : 0;
    }
    episodes.push_back(std::move(e));
    s += static_cast<std::size_t>(options.stride_actions);
  }
  return episodes;
}

}  // namespace hindsight::tracks
