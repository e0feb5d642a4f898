#include "tracks/summary.h"

#include <algorithm>
#include <map>
#include <system_error>

#include "core/error.h"

namespace hindsight::tracks {
namespace {

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

void Add(const FileSummary& f, SourceSummary* s) {
  s->files += 1;
  s->tracks += f.tracks;
  s->usable_tracks += static_cast<int>(f.usable_track_ids.size());
  s->episodes += f.episodes;
  s->interpolated_episodes += f.interpolated_episodes;
  s->refused_files += f.refused.empty() ? 0 : 1;
}

}  // namespace

std::string_view ToString(TrackFileKind kind) {
  switch (kind) {
    case TrackFileKind::kCitrPedestrians:
      return "citr_pedestrians";
    case TrackFileKind::kCitrVehicle:
      return "citr_vehicle";
    case TrackFileKind::kEthUcy:
      return "eth_ucy";
  }
  return "unknown";
}

std::vector<TrackFile> FindTrackFiles(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    ThrowIo("track data folder {}: not a readable directory", folder.string());
  std::vector<TrackFile> files;
  fs::recursive_directory_iterator it(folder, ec);
  if (ec) ThrowIo("track data folder {}: {}", folder.string(), ec.message());
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) ThrowIo("track data folder {}: {}", folder.string(), ec.message());
    if (!it->is_regular_file(ec)) continue;
    const fs::path relative = it->path().lexically_relative(folder);
    const std::string name = it->path().filename().string();
    TrackFile f;
    f.path = it->path();
    f.relative_path = relative.generic_string();
    bool in_eth_ucy = false;
    for (const fs::path& part : relative.parent_path()) in_eth_ucy |= part == "eth_ucy";
    if (EndsWith(name, "_traj_ped_filtered.csv")) {
      f.kind = TrackFileKind::kCitrPedestrians;
      f.source = relative.parent_path().generic_string();
    } else if (EndsWith(name, "_traj_veh_filtered.csv")) {
      f.kind = TrackFileKind::kCitrVehicle;
      f.source = relative.parent_path().generic_string();
    } else if (in_eth_ucy && it->path().extension() == ".txt") {
      f.kind = TrackFileKind::kEthUcy;
      f.source = (relative.parent_path() / relative.stem()).generic_string();
    } else {
      continue;
    }
    if (f.source.empty()) f.source = ".";
    files.push_back(std::move(f));
  }
  std::sort(files.begin(), files.end(), [](const TrackFile& a, const TrackFile& b) {
    return a.relative_path < b.relative_path;
  });
  return files;
}

std::vector<Track> LoadTrackFile(const TrackFile& file) {
  switch (file.kind) {
    case TrackFileKind::kCitrPedestrians:
      return LoadCitrPedestrians(file.path);
    case TrackFileKind::kCitrVehicle:
      return LoadCitrVehicle(file.path);
    case TrackFileKind::kEthUcy:
      return LoadEthUcy(file.path);
  }
  HINDSIGHT_CHECK(false);
  return {};
}

std::string SummaryOptions::Validate() const {
  if (std::string error = path.Validate(); !error.empty()) return "path." + error;
  if (std::string error = episode.Validate(); !error.empty()) return "episode." + error;
  return "";
}

DataSummary SummarizeFolder(const std::filesystem::path& folder, const SummaryOptions& options) {
  if (std::string error = options.Validate(); !error.empty()) ThrowInvalid("summary: {}", error);
  DataSummary summary;
  std::map<std::string, SourceSummary> by_source;
  summary.total.source = "total";
  for (const TrackFile& file : FindTrackFiles(folder)) {
    if (file.kind == TrackFileKind::kCitrVehicle) continue;
    FileSummary f;
    f.relative_path = file.relative_path;
    f.source = file.source;
    f.kind = file.kind;
    const std::vector<Track> tracks = LoadTrackFile(file);
    f.tracks = static_cast<int>(tracks.size());
    const ResampleOptions to_input{options.path.input_rate_hz, options.path.upsampling};
    for (const Track& track : tracks) {
      if (std::string refusal = ResampleRefusal(track, to_input); !refusal.empty()) {
        f.refused = std::move(refusal);
        break;
      }
      const std::vector<Episode> episodes =
          SplitEpisodes(RunHardwarePath(track, options.path), options.episode, SceneAnchor{});
      if (episodes.empty()) continue;
      f.usable_track_ids.push_back(track.id);
      f.episodes += static_cast<int>(episodes.size());
      for (const Episode& e : episodes) f.interpolated_episodes += e.interpolated ? 1 : 0;
    }
    if (!f.refused.empty()) {
      f.usable_track_ids.clear();
      f.episodes = 0;
      f.interpolated_episodes = 0;
    }
    SourceSummary& s = by_source[f.source];
    s.source = f.source;
    Add(f, &s);
    Add(f, &summary.total);
    summary.files.push_back(std::move(f));
  }
  for (auto& [name, s] : by_source) summary.sources.push_back(std::move(s));
  return summary;
}

}  // namespace hindsight::tracks
