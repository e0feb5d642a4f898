#include "tracks/summary.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/temp_dir_test_base.h"

namespace hindsight::tracks {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

class SummaryTest : public hindsight::testing::TempDirTest {
 protected:
  SummaryTest() : TempDirTest("hindsight-tracks-summary") {}

  void Write(const std::string& relative, const std::string& text) {
    const std::filesystem::path path = dir_ / relative;
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }

  // A CITR pedestrian file: agent 1 walks `frames` frames east at 1.2 m/s,
  // agent 2 is seen for 10 frames only.
  static std::string CitrFile(int frames) {
    std::string s = "id,frame,label,x_est,y_est,vx_est,vy_est\n";
    for (int f = 0; f < frames; ++f) s += fmt::format("1,{},ped,{},0,1.2,0\n", f, 1.2 * f / 29.97);
    for (int f = 0; f < 10; ++f) s += fmt::format("2,{},ped,0,{},0,1\n", f, f / 29.97);
    return s;
  }
  // An ETH/UCY file: agent 7 walks north 0.5 m per 0.4 s for `steps` + 1 frames.
  static std::string EthFile(int steps) {
    std::string s;
    for (int k = 0; k <= steps; ++k) s += fmt::format("{}.0\t7.0\t1.0\t{}\n", 10 * k, 0.5 * k);
    return s;
  }
};

TEST_F(SummaryTest, FindsTrackFilesByTheirNameRules) {
  Write("citr/a/x_traj_ped_filtered.csv", CitrFile(20));
  Write("citr/a/x_traj_veh_filtered.csv", "");
  Write("citr/a/x_ratio_pixel2meter.txt", "53.7\n");
  Write("eth_ucy/hotel.txt", EthFile(3));
  Write("README.md", "# data\n");
  Write("other/notes.txt", "not eth\n");
  const std::vector<TrackFile> files = FindTrackFiles(dir_);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].relative_path, "citr/a/x_traj_ped_filtered.csv");
  EXPECT_EQ(files[0].kind, TrackFileKind::kCitrPedestrians);
  EXPECT_EQ(files[0].source, "citr/a");
  EXPECT_EQ(files[1].kind, TrackFileKind::kCitrVehicle);
  EXPECT_EQ(files[2].relative_path, "eth_ucy/hotel.txt");
  EXPECT_EQ(files[2].kind, TrackFileKind::kEthUcy);
  EXPECT_EQ(files[2].source, "eth_ucy/hotel");
  EXPECT_EQ(LoadTrackFile(files[2]).size(), 1u);
  EXPECT_THROW(FindTrackFiles(dir_ / "missing"), IoError);
  EXPECT_EQ(ToString(TrackFileKind::kEthUcy), "eth_ucy");
}

TEST_F(SummaryTest, CountsEpisodesPerSourceAndRefusesUninterpolatedSlowFiles) {
  // Agent 1: 20 s at 29.97 Hz -> 2 Hz positions 0 .. 19.5 s (40): starts
  // 2, 8, ..., 32 (s + 6 <= 39): 6 episodes. Agent 2 (10 frames) has none.
  Write("citr/a/x_traj_ped_filtered.csv", CitrFile(600));
  // 24 steps at 2.5 Hz = 9.6 s -> 2 Hz positions 0 .. 9.5 s (20): starts 2, 8.
  Write("eth_ucy/hotel.txt", EthFile(24));
  Write("citr/a/x_traj_veh_filtered.csv", "not even read");

  const DataSummary refused = SummarizeFolder(dir_, {});
  ASSERT_EQ(refused.files.size(), 2u);
  EXPECT_EQ(refused.files[0].tracks, 2);
  EXPECT_EQ(refused.files[0].usable_track_ids, (std::vector<std::string>{"1"}));
  EXPECT_EQ(refused.files[0].episodes, 6);
  EXPECT_EQ(refused.files[0].refused, "");
  EXPECT_THAT(refused.files[1].refused, HasSubstr("2.5 Hz, slower than the 12 Hz target"));
  EXPECT_EQ(refused.files[1].episodes, 0);
  EXPECT_EQ(refused.total.refused_files, 1);

  SummaryOptions linear;
  linear.path.upsampling = Interpolation::kLinear;
  const DataSummary s = SummarizeFolder(dir_, linear);
  ASSERT_EQ(s.sources.size(), 2u);
  EXPECT_EQ(s.sources[0].source, "citr/a");
  EXPECT_EQ(s.sources[0].episodes, 6);
  EXPECT_EQ(s.sources[0].interpolated_episodes, 0);
  EXPECT_EQ(s.sources[1].source, "eth_ucy/hotel");
  EXPECT_EQ(s.sources[1].tracks, 1);
  EXPECT_EQ(s.sources[1].usable_tracks, 1);
  EXPECT_EQ(s.sources[1].episodes, 2);
  EXPECT_EQ(s.sources[1].interpolated_episodes, 2);
  EXPECT_EQ(s.total.files, 2);
  EXPECT_EQ(s.total.tracks, 3);
  EXPECT_EQ(s.total.usable_tracks, 2);
  EXPECT_EQ(s.total.episodes, 8);
  EXPECT_EQ(s.total.refused_files, 0);
}

TEST_F(SummaryTest, BadOptionsAndMalformedFilesAreErrors) {
  SummaryOptions bad;
  bad.episode.num_actions = 0;
  EXPECT_EQ(ErrorOf([&] { SummarizeFolder(dir_, bad); }),
            "summary: episode.num_actions = 0: must be >= 1");
  Write("eth_ucy/broken.txt", "0\t1\t0\n");
  EXPECT_THAT(ErrorOf([&] { SummarizeFolder(dir_, {}); }),
              HasSubstr("broken.txt:1: 3 fields: expected 4"));
}

TEST_F(SummaryTest, AnEmptyFolderHasNothingToCount) {
  const DataSummary s = SummarizeFolder(dir_, {});
  EXPECT_TRUE(s.files.empty());
  EXPECT_TRUE(s.sources.empty());
  EXPECT_EQ(s.total.tracks, 0);
}

}  // namespace
}  // namespace hindsight::tracks
