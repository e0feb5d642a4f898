// Recorded human (and vehicle) tracks and their loaders (docs/method.md §3, "real
// pedestrians"; the files and their sources: docs/socialnav.md, "The real-data folder").
//
// A Track is one agent's positions on a uniform time grid at the recording's
// frame rate, from its first to its last observed frame, with an explicit mask:
// a frame where the file has no row for the agent is unobserved (its position
// is NaN), never filled in. Resampling (resample.h) and the hardware log path
// (hardware_path.h) work on this type, so a user's own 12 Hz lidar log enters
// the same path through Track::FromSamples.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace hindsight::tracks {

/// Where a track comes from (it decides nothing in the processing; it is kept
/// so that results can cite their source).
enum class TrackSource {
  kCitrPedestrian,  ///< CITR `*_traj_ped_filtered.csv`
  kCitrVehicle,     ///< CITR `*_traj_veh_filtered.csv` (the golf cart)
  kEthUcy,          ///< ETH / UCY `frame agent_id x y` text file
  kUser,            ///< built in memory (Track::FromSamples)
};

/// "citr_pedestrian", "citr_vehicle", "eth_ucy", "user".
std::string_view ToString(TrackSource source);

/// CITR recordings: 29.97 frames per second, frame ids step by 1 (data README).
inline constexpr double kCitrFrameRateHz = 29.97;
/// ETH/UCY benchmark files: frame ids step by 10 ...
inline constexpr int kEthUcyFrameStep = 10;
/// ... and one step of 10 frame ids is 0.4 s (2.5 Hz).
inline constexpr double kEthUcyStepS = 0.4;

/// The most samples a loaded track may span, first to last frame (gaps
/// included): 9 hours at CITR's 29.97 Hz, 111 at ETH/UCY's 2.5 Hz. A frame id
/// far from the agent's others is a broken file, and its grid would not fit
/// in memory.
inline constexpr std::size_t kMaxTrackSamples = 1'000'000;

/// One agent's recorded positions on a uniform time grid.
///
/// Invariants (checked by Validate()): all per-sample vectors have size();
/// `heading_rad` and `speed_mps` are either empty or have size(); time_s[i] =
/// time_s[0] + i / frame_rate_hz; the first and last samples are observed; an
/// unobserved sample is never marked interpolated.
struct Track {
  /// The agent's id in its file ("17"), or a caller's name.
  std::string id;
  /// The file it was read from ("" when built in memory).
  std::string source_file;
  TrackSource source = TrackSource::kUser;
  /// Sampling rate of the grid, Hz (> 0).
  double frame_rate_hz = 0.0;
  /// Time of each sample, seconds (recording clock: frame id / frame rate).
  std::vector<double> time_s;
  /// Position of each sample in the recording's world frame, metres; NaN where
  /// unobserved.
  std::vector<Point2> position_m;
  /// True where the sample has a position (measured, or interpolated when
  /// `interpolated` says so).
  std::vector<bool> observed;
  /// True where the position was interpolated between two observed samples of
  /// a slower recording (resample.h), not measured. All false on loading.
  std::vector<bool> interpolated;
  /// Recorded heading, rad counter-clockwise from +x, where the file has one
  /// (CITR vehicle `psi_est`; CITR pedestrian atan2(vy_est, vx_est)); empty
  /// otherwise. NaN where unobserved.
  std::vector<double> heading_rad;
  /// Recorded speed, m/s, where the file has one (CITR vehicle `vel_est`; CITR
  /// pedestrian |(vx_est, vy_est)|); empty otherwise. NaN where unobserved.
  std::vector<double> speed_mps;

  /// Number of samples on the grid.
  std::size_t size() const { return time_s.size(); }
  /// Number of observed samples.
  std::size_t num_observed() const;
  /// time_s.back() - time_s.front(), seconds (0 for an empty track).
  double duration_s() const;
  /// "track 17 of <file>" (or "track 17" when built in memory), for messages.
  std::string Describe() const;
  /// "" when the invariants above hold, otherwise a message naming the track,
  /// the field and the value.
  std::string Validate() const;

  /// A track at `frame_rate_hz` starting at `start_time_s`, sample i at
  /// start_time_s + i / frame_rate_hz. `observed` empty means all observed;
  /// otherwise it must have positions.size() entries (positions at unobserved
  /// samples are ignored and stored as NaN). Throws InvalidInput when the result
  /// breaks an invariant (no samples, a non-positive rate, an unobserved first or
  /// last sample, a non-finite observed position).
  static Track FromSamples(std::string id, double frame_rate_hz, double start_time_s,
                           const std::vector<Point2>& positions_m,
                           const std::vector<bool>& observed = {});
};

/// Loads a CITR pedestrian file (`id,frame,label,x_est,y_est,vx_est,vy_est`;
/// the columns are found by name, extra columns are ignored), one Track per id,
/// ordered by id. Frame rate kCitrFrameRateHz; time = frame / 29.97 s.
/// Throws IoError when the file cannot be read; InvalidInput, naming
/// file:line and the field, when a column is missing, a row has the wrong
/// number of fields, a value is not a finite number (id and frame: not a
/// non-negative integer), `label` is not "ped", an (id, frame) pair repeats, or
/// the file has no data rows.
std::vector<Track> LoadCitrPedestrians(const std::filesystem::path& path);

/// Loads a CITR vehicle file (`id,frame,label,x_est,y_est,psi_est,vel_est`),
/// label "veh"; otherwise as LoadCitrPedestrians. heading_rad and speed_mps hold
/// psi_est and vel_est.
std::vector<Track> LoadCitrVehicle(const std::filesystem::path& path);

/// Loads an ETH/UCY benchmark file: one row `frame agent_id x y` per line,
/// separated by tabs (any run of spaces or tabs is accepted), metres; frame and
/// agent ids are integers, possibly written "10.0". One Track per agent ordered
/// by id, at 2.5 Hz (frame step kEthUcyFrameStep = 0.4 s; time = frame / 10 *
/// 0.4 s). A frame step missing inside an agent's span is an unobserved sample:
/// the gap is kept, never interpolated. Throws IoError when the file cannot be
/// read; InvalidInput naming file:line when a row has other than 4 fields, a
/// value is not a number (ids: not a non-negative integer), an agent's frame is
/// not its first frame plus a multiple of 10, an (agent, frame) pair repeats,
/// or the file has no rows.
std::vector<Track> LoadEthUcy(const std::filesystem::path& path);

}  // namespace hindsight::tracks
