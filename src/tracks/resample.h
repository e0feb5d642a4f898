// Bringing a recorded track to another rate (docs/method.md §3: "CITR (30 Hz) reaches
// 12 Hz by taking the nearest frames; ETH/UCY (2.5 Hz) only through explicit,
// documented interpolation").
//
// The output grid starts at the track's first sample: t_k = t_0 + k / rate_hz,
// k = 0 .. floor((t_last - t_0) * rate_hz) (up to 1e-9 of a sample), so it
// never runs past the recording.
//
// Downsampling (source rate >= target rate): nearest frames, always. Sample k
// takes the source sample i nearest in time, i = the nearest integer to
// x = k * source_rate / rate_hz, exact halves going to the earlier sample. Its
// time error |t_k - t_i| is at most half a source period (NearestFrameMaxErrorS:
// 16.7 ms for CITR's 29.97 Hz). When that sample is unobserved, sample k is
// unobserved: a farther frame is never borrowed.
//
// Upsampling (source rate < target rate): refused unless `upsampling` is
// Interpolation::kLinear, because repeating the nearest frame would turn a
// steady walk into a stop-and-go one (each 2.5 Hz position held for ~5 samples
// at 12 Hz), and interpolating invents positions that nobody observed. With
// kLinear, sample k lies between source samples i = floor(x) and i + 1 at
// fraction f = x - i: when f is 0 (up to 1e-9) the source sample is copied as
// is; otherwise, when both are observed, p = (1 - f) p_i + f p_{i+1} (heading:
// h_i + f * wrap(h_{i+1} - h_i), wrapped; speed: linear) and the sample is
// marked `interpolated`; when either is unobserved, sample k is unobserved:
// never across a gap.
#pragma once

#include <string>

#include "tracks/track.h"

namespace hindsight::tracks {

/// How a recording slower than the target rate may be brought up to it.
enum class Interpolation {
  kNone,    ///< refuse (the default: nothing unobserved is invented silently)
  kLinear,  ///< linear interpolation between consecutive observed samples
};

/// "none" / "linear".
std::string_view ToString(Interpolation interpolation);
/// Parses "none" / "linear"; throws InvalidInput naming the value otherwise.
Interpolation ParseInterpolation(std::string_view name);

/// Options of Resample.
struct ResampleOptions {
  /// Target rate, Hz (finite, > 0). 12 Hz is the hardware's lidar rate.
  double rate_hz = 12.0;
  /// What to do when the source is slower than rate_hz (see the file comment).
  Interpolation upsampling = Interpolation::kNone;

  /// "" when valid, otherwise a message naming the field and value.
  std::string Validate() const;
};

/// Largest time error of the nearest-frame rule for a source at
/// `source_rate_hz`: half a source period, 0.5 / source_rate_hz seconds.
double NearestFrameMaxErrorS(double source_rate_hz);

/// Why Resample(track, options) would refuse the track, or "" when it would
/// not (the track's rate is at least options.rate_hz, or upsampling is
/// requested). The message names the track, both rates and the option to set.
std::string ResampleRefusal(const Track& track, const ResampleOptions& options);

/// `track` on the grid of options.rate_hz by the rules of the file comment; id,
/// source and source file are kept, frame_rate_hz becomes options.rate_hz.
/// Trailing output samples that come out unobserved are dropped, so the result
/// is again a valid Track (its first sample is the source's first, observed). A
/// track already at the target rate comes back unchanged. Throws InvalidInput
/// when the options or the track are invalid (Track::Validate) or when
/// ResampleRefusal says so.
Track Resample(const Track& track, const ResampleOptions& options);

}  // namespace hindsight::tracks
