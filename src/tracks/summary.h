// Which recorded tracks of a data folder are long enough for an episode
// (episode.h), per source: what `hindsight` reports before scoring real
// pedestrians.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tracks/episode.h"
#include "tracks/hardware_path.h"
#include "tracks/track.h"

namespace hindsight::tracks {

/// The kinds of track file a data folder may hold.
enum class TrackFileKind {
  kCitrPedestrians,  ///< `*_traj_ped_filtered.csv`
  kCitrVehicle,      ///< `*_traj_veh_filtered.csv`
  kEthUcy,           ///< `*.txt` inside a folder named `eth_ucy`
};

/// "citr_pedestrians", "citr_vehicle", "eth_ucy".
std::string_view ToString(TrackFileKind kind);

/// A track file found in a data folder.
struct TrackFile {
  /// Full path of the file.
  std::filesystem::path path;
  /// Path relative to the folder searched, '/'-separated ("citr/vci_front/x.csv").
  std::string relative_path;
  TrackFileKind kind = TrackFileKind::kCitrPedestrians;
  /// What results are grouped by: for CITR the recording's folder
  /// ("citr/vci_front": one experiment setting), for ETH/UCY the file without
  /// its extension ("eth_ucy/biwi_hotel": one scene).
  std::string source;
};

/// The track files under `folder`, searched recursively, by the name rules of
/// TrackFileKind (other files, e.g. READMEs and CITR's pixel-to-metre ratios,
/// are ignored), ordered by relative path. Throws IoError when `folder` is not
/// a readable directory.
std::vector<TrackFile> FindTrackFiles(const std::filesystem::path& folder);

/// The tracks of `file` by the loader of its kind (LoadCitrPedestrians,
/// LoadCitrVehicle or LoadEthUcy); throws what that loader throws.
std::vector<Track> LoadTrackFile(const TrackFile& file);

/// Options of SummarizeFolder.
struct SummaryOptions {
  /// The hardware path every track goes through. Its `upsampling` decides
  /// whether ETH/UCY files (2.5 Hz) are interpolated or reported as refused.
  HardwarePathOptions path;
  /// How tracks are cut into episodes.
  EpisodeOptions episode;

  /// "" when valid, otherwise a message naming the field and value.
  std::string Validate() const;
};

/// One pedestrian file of the summary.
struct FileSummary {
  std::string relative_path;
  std::string source;
  TrackFileKind kind = TrackFileKind::kCitrPedestrians;
  /// Tracks (agents) in the file.
  int tracks = 0;
  /// Ids of the tracks with at least one episode, in file order.
  std::vector<std::string> usable_track_ids;
  /// Episodes over all its tracks.
  int episodes = 0;
  /// Of those, episodes with an interpolated position.
  int interpolated_episodes = 0;
  /// Non-empty when the file could not go through the path at all: the
  /// reason (e.g. 2.5 Hz without requested interpolation).
  std::string refused;
};

/// The files of one source added up.
struct SourceSummary {
  std::string source;
  int files = 0;
  int tracks = 0;
  /// Tracks with at least one episode.
  int usable_tracks = 0;
  int episodes = 0;
  int interpolated_episodes = 0;
  /// Files refused (FileSummary::refused).
  int refused_files = 0;
};

/// What SummarizeFolder found.
struct DataSummary {
  /// One row per pedestrian file, by relative path.
  std::vector<FileSummary> files;
  /// One row per source, by name.
  std::vector<SourceSummary> sources;
  /// All sources added up (source = "total").
  SourceSummary total;
};

/// Loads every pedestrian file under `folder` (CITR pedestrians and ETH/UCY;
/// vehicle files are not pedestrians and are left out), runs each track
/// through RunHardwarePath(options.path) and SplitEpisodes(options.episode),
/// and counts. The scene anchor does not change the counts (alignment is
/// rigid). Noise, when options.path asks for it, uses noise_seed for every
/// track. Throws InvalidInput when the options are invalid or a file is
/// malformed (the loader's message), IoError when the folder or a file cannot
/// be read.
DataSummary SummarizeFolder(const std::filesystem::path& folder, const SummaryOptions& options);

}  // namespace hindsight::tracks
