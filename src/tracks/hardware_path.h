// The hardware log path of the social-navigation study (docs/method.md §3): "human
// positions at 12 Hz from a 2-D lidar, in a map frame; a simple moving
// average, resampled to the 2 Hz action rate; the action is the heading
// between consecutive smoothed positions". Real recorded tracks (track.h) go
// through exactly this path, so a real pedestrian reaches the planner the way
// a lidar-tracked one did:
//
//   recorded track --Resample--> 12 Hz --noise (optional)--> SMA (centred)
//     --Resample (nearest frames; 12 -> 2 Hz is exact decimation)--> 2 Hz
//     --HeadingsBetween--> one heading action per 0.5 s step
//
// Each stage is a public function so that it can be checked on its own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tracks/resample.h"
#include "tracks/track.h"

namespace hindsight::tracks {

/// Options of RunHardwarePath. The defaults are the hardware's.
struct HardwarePathOptions {
  /// Rate of the lidar positions, Hz (finite, > 0). A recording at another rate
  /// is first brought to it by Resample.
  double input_rate_hz = 12.0;
  /// How a recording slower than input_rate_hz may reach it (resample.h); kNone
  /// refuses it (ETH/UCY at 2.5 Hz needs kLinear, requested explicitly).
  Interpolation upsampling = Interpolation::kNone;
  /// Standard deviation of the Gaussian noise added to each coordinate of each
  /// observed input position, metres (>= 0; 0 = none), emulating the lidar.
  double noise_stddev_m = 0.0;
  /// Seed of that noise (the same seed gives the same noise, bit for bit).
  std::uint64_t noise_seed = 0;
  /// Samples in the centred simple moving average at input_rate_hz (odd, >= 1;
  /// 1 = no smoothing). 5 samples at 12 Hz span 1/3 s: they average out lidar
  /// jitter and leave a pedestrian's turn, which takes about a second, intact.
  int sma_window = 5;
  /// The planner's action rate, Hz (finite, > 0, <= input_rate_hz).
  double action_rate_hz = 2.0;
  /// A step between consecutive smoothed 2 Hz positions shorter than this,
  /// metres (>= 0), is "stationary": its heading is noise, so the previous
  /// heading is kept (HeadingsBetween). 0.1 m per 0.5 s is 0.2 m/s, a fifth of
  /// a slow walk.
  double stationary_step_m = 0.1;

  /// "" when valid, otherwise a message naming the field and value.
  std::string Validate() const;
};

/// One action of the pedestrian: the heading from smoothed position k to k + 1.
struct HeadingAction {
  /// atan2(dy, dx), wrapped to (-pi, pi], rad counter-clockwise from +x of the
  /// recording's frame; NaN when not `defined`.
  double heading_rad = 0.0;
  /// |p_{k+1} - p_k|, metres; NaN when either position is unobserved.
  double step_m = 0.0;
  /// Both positions are observed and a heading is known (see HeadingsBetween).
  bool defined = false;
  /// step_m < stationary_step_m: the heading was carried over, not measured.
  bool stationary = false;
  /// Either position depends on an interpolated input sample.
  bool interpolated = false;
};

/// The hardware log of one human: smoothed positions at the action rate and
/// the heading actions between them.
struct HumanPath {
  /// Smoothed positions at action_rate_hz (id, source and file of the input;
  /// `interpolated` marks positions whose smoothing window held an
  /// interpolated sample; no heading or speed channels).
  Track positions;
  /// actions[k] goes from positions sample k to k + 1 (size() - 1 of them).
  std::vector<HeadingAction> actions;
};

/// `track` with independent N(0, stddev_m^2) noise added to x and then y of
/// every observed sample in order, drawn from Rng(seed). stddev_m = 0 returns
/// the track unchanged and draws nothing. Throws InvalidInput when stddev_m is
/// negative or not finite, or the track is invalid.
Track AddPositionNoise(const Track& track, double stddev_m, std::uint64_t seed);

/// Centred simple moving average of the positions over `window` samples
/// (odd, >= 1), within each run of consecutive observed samples (never across
/// a gap). Edges: the window shrinks symmetrically, so a sample d < window / 2
/// samples from the nearest end of its run averages the 2d + 1 samples around
/// it, and a run's first and last samples are kept as they are. A walk at
/// constant velocity is therefore reproduced exactly, ends included. A sample
/// is marked interpolated when any sample of its window was. Heading and speed
/// channels are dropped. Throws InvalidInput when the window is even or < 1, or
/// the track is invalid.
Track MovingAverage(const Track& track, int window);

/// The heading actions between consecutive samples of `positions` (size() - 1
/// of them; none for a single sample). Action k is defined when samples k and
/// k + 1 are both observed; its heading is atan2 of the step, wrapped to
/// (-pi, pi]. Stationary steps (step_m < stationary_step_m) keep a heading
/// from a moving step of the same run of defined actions: the nearest earlier
/// one, or, at the start of a run, the nearest later one; a run with no moving
/// step has no heading at all (its actions are stationary and not defined).
/// Throws InvalidInput when stationary_step_m is negative or not finite, or the
/// track is invalid.
std::vector<HeadingAction> HeadingsBetween(const Track& positions, double stationary_step_m);

/// The whole path of the file comment: Resample to input_rate_hz, noise,
/// MovingAverage, Resample to action_rate_hz (nearest frames), HeadingsBetween.
/// Throws InvalidInput when the options are invalid (naming the field), the
/// track is invalid, or it is slower than input_rate_hz and upsampling is
/// kNone (the message says why and what to set).
HumanPath RunHardwarePath(const Track& recorded, const HardwarePathOptions& options);

}  // namespace hindsight::tracks
