// Placing a real pedestrian into the social-navigation scene (docs/method.md §3, issue
// 5 "placed into the scene (aligned to the human's start and direction)").
//
// A HumanPath (hardware_path.h) is cut into episodes of N heading actions
// (N = 6, the planner's horizon) at the action rate, each preceded by H
// history actions (H = 2: one second at 2 Hz). The history fixes the human's
// initial direction: the direction of the chord from the history's first
// position to the episode's start position. A rigid transform (rotation and
// translation; no scaling, so real step lengths and turns are kept) then maps
// the start position onto the scene's human start and the initial direction
// onto the scene's "straight" direction. In the scene frame, a human who
// keeps walking the way they came heads straight (aligned heading ~
// straight_heading_rad), a left turn shows as a heading above it, a right turn
// below. The behavior cue δ is computed elsewhere from the aligned first
// headings (Episode::headings_rad), as on the hardware.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "tracks/hardware_path.h"

namespace hindsight::tracks {

/// A planar rigid motion: p -> R(rotation_rad) p + translation_m.
struct RigidTransform2 {
  double rotation_rad = 0.0;
  Point2 translation_m;

  /// The transformed position.
  Point2 Apply(Point2 p) const;
  /// The transformed heading, wrapped to (-pi, pi].
  double ApplyToHeading(double heading_rad) const;
  /// The transform that takes `from_position` to `to_position` and the
  /// direction `from_heading_rad` to `to_heading_rad`.
  static RigidTransform2 Aligning(Point2 from_position, double from_heading_rad, Point2 to_position,
                                  double to_heading_rad);
};

/// Where the scene puts its human: the social-navigation world's start
/// position and its "straight" direction (the socialnav module's values; the
/// defaults are only the origin and +x).
struct SceneAnchor {
  /// The human's start position in the scene frame, metres.
  Point2 human_start_m;
  /// The direction of the scene's "straight" human goal from the start, rad.
  double straight_heading_rad = 0.0;
};

/// Options of SplitEpisodes.
struct EpisodeOptions {
  /// N, heading actions per episode (>= 1); 6 is the planner's horizon.
  int num_actions = 6;
  /// H, actions of history before the episode (>= 1); they fix the initial
  /// direction. 2 actions at 2 Hz: the last second before the start.
  int history_actions = 2;
  /// Actions between the starts of consecutive episodes (>= 1); N gives
  /// episodes whose futures do not overlap.
  int stride_actions = 6;
  /// The history chord must be at least this long, metres (>= 0), for the
  /// initial direction to mean anything; 0.2 m in a second is a slow shuffle.
  double min_history_displacement_m = 0.2;
  /// Whether episodes may contain interpolated positions (ETH/UCY reaches 12 Hz
  /// only by interpolation; such episodes are flagged either way).
  bool allow_interpolated = true;

  /// "" when valid, otherwise a message naming the field and value.
  std::string Validate() const;
};

/// One real pedestrian episode in the scene frame.
struct Episode {
  std::string track_id;
  std::string source_file;
  TrackSource source = TrackSource::kUser;
  /// Index into the HumanPath's positions of the episode's start (s >= H).
  int start_index = 0;
  /// Recording time of the start, seconds.
  double start_time_s = 0.0;
  /// The initial direction in the recording's frame, rad (the history chord).
  double initial_direction_rad = 0.0;
  /// Recording frame -> scene frame.
  RigidTransform2 to_scene;
  /// H + 1 positions p_{s-H} .. p_s in the scene frame, metres; the last one is
  /// the anchor's human start.
  std::vector<Point2> history_positions_m;
  /// H history headings (actions s-H .. s-1) in the scene frame, rad.
  std::vector<double> history_headings_rad;
  /// N + 1 positions p_s .. p_{s+N} in the scene frame, metres.
  std::vector<Point2> positions_m;
  /// The N heading actions s .. s+N-1 in the scene frame, rad in (-pi, pi]:
  /// the observed human action trajectory â^H; its first entries are the
  /// behavior cue's input.
  std::vector<double> headings_rad;
  /// N step lengths, metres.
  std::vector<double> steps_m;
  /// N flags: the heading was carried over a stationary step.
  std::vector<bool> stationary;
  /// Number of stationary actions among the N.
  int num_stationary = 0;
  /// Any position of the episode or its history depends on interpolation.
  bool interpolated = false;
};

/// The episodes of `path`: scanning start indices s = H, H + 1, ..., an episode
/// starts at s when positions s-H .. s+N are all observed, actions s-H ..
/// s+N-1 all defined (HeadingsBetween), the history chord |p_s - p_{s-H}| is
/// at least min_history_displacement_m, and (unless allow_interpolated) no
/// position is interpolated; the next candidate start is then s + stride,
/// otherwise s + 1. Each is aligned to `anchor` as in the file comment. Throws
/// InvalidInput when the options are invalid or the path's sizes disagree.
std::vector<Episode> SplitEpisodes(const HumanPath& path, const EpisodeOptions& options,
                                   const SceneAnchor& anchor);

}  // namespace hindsight::tracks
