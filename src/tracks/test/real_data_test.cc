// The loaders and the hardware path on the real recordings in
// $HINDSIGHT_DATA_DIR (core/test/real_data_dir.h; read in place, never copied).
// Without the data every test here is skipped with one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/test/real_data_dir.h"
#include "tracks/episode.h"
#include "tracks/hardware_path.h"
#include "tracks/resample.h"
#include "tracks/summary.h"
#include "tracks/track.h"

namespace hindsight::tracks {
namespace {

using ::testing::HasSubstr;

// Every test needs the data: the fixture skips the whole suite without them.
class RealDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    HINDSIGHT_SKIP_WITHOUT_REAL_DATA();
    data_dir_ = *::hindsight::testing::RealDataDir();
  }
  /// The real-data folder (the one that holds citr/ and eth_ucy/).
  const std::filesystem::path& DataDir() const { return data_dir_; }

 private:
  std::filesystem::path data_dir_;
};

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Speeds from displacements over `lag` samples, all tracks of a file.
std::vector<double> FiniteDifferenceSpeeds(const std::vector<Track>& tracks, int lag) {
  std::vector<double> speeds;
  for (const Track& t : tracks)
    for (std::size_t i = 0; i + lag < t.size(); ++i)
      if (t.observed[i] && t.observed[i + lag])
        speeds.push_back(std::hypot(t.position_m[i + lag].x_m - t.position_m[i].x_m,
                                    t.position_m[i + lag].y_m - t.position_m[i].y_m) *
                         t.frame_rate_hz / lag);
  return speeds;
}

TEST_F(RealDataTest, EthUcyAgentCountsMatchTheReadme) {
  const std::map<std::string, std::size_t> expected = {{"biwi_hotel", 389},
                                                       {"crowds_zara01", 148},
                                                       {"crowds_zara02", 204},
                                                       {"students001", 415},
                                                       {"uni_examples", 118}};
  for (const auto& [name, count] : expected) {
    const std::vector<Track> tracks = LoadEthUcy(DataDir() / "eth_ucy" / (name + ".txt"));
    EXPECT_EQ(tracks.size(), count) << name;
    for (const Track& t : tracks) {
      EXPECT_DOUBLE_EQ(t.frame_rate_hz, 2.5);
      EXPECT_EQ(t.Validate(), "") << name;
    }
    // Pedestrians walk: the median speed over 0.4 s steps is a walking pace.
    const double median = Median(FiniteDifferenceSpeeds(tracks, 1));
    EXPECT_GT(median, 0.3) << name;
    EXPECT_LT(median, 2.5) << name;
  }
}

TEST_F(RealDataTest, CitrPedestriansWalkAtPlausibleSpeeds) {
  const std::filesystem::path file =
      DataDir() / "citr" / "p2p_bi" / "bidirection_no_vehicle_3v7_01_traj_ped_filtered.csv";
  const std::vector<Track> tracks = LoadCitrPedestrians(file);
  ASSERT_EQ(tracks.size(), 10u);
  std::vector<double> recorded;
  for (const Track& t : tracks) {
    EXPECT_EQ(t.frame_rate_hz, kCitrFrameRateHz);
    EXPECT_EQ(t.num_observed(), t.size());  // CITR tracks are unbroken
    for (double s : t.speed_mps) recorded.push_back(s);
  }
  // Over 12 frames (0.4 s) the finite-difference median is a walking pace and
  // agrees with the file's own velocity estimates.
  const double median = Median(FiniteDifferenceSpeeds(tracks, 12));
  EXPECT_GT(median, 0.5);
  EXPECT_LT(median, 2.5);
  EXPECT_NEAR(Median(recorded), median, 0.1 * median);
}

TEST_F(RealDataTest, CitrVehicleHeadingAndSpeedMatchItsPath) {
  const std::vector<Track> cart = LoadCitrVehicle(DataDir() / "citr" / "vci_front" /
                                                  "front_interaction_01_traj_veh_filtered.csv");
  ASSERT_EQ(cart.size(), 1u);
  const Track& t = cart[0];
  std::vector<double> heading_error;
  for (std::size_t i = 0; i + 6 < t.size(); ++i) {
    const double dx = t.position_m[i + 6].x_m - t.position_m[i].x_m;
    const double dy = t.position_m[i + 6].y_m - t.position_m[i].y_m;
    heading_error.push_back(std::abs(WrapAngle(std::atan2(dy, dx) - t.heading_rad[i])));
  }
  EXPECT_LT(Median(heading_error), 0.1);
  // vel_est is the recording's filtered estimate: within 10 % of the path's
  // own speed here (5 %: 4.53 against 4.77 m/s).
  const double path_speed = Median(FiniteDifferenceSpeeds(cart, 6));
  EXPECT_GT(path_speed, 2.0);
  EXPECT_NEAR(Median(t.speed_mps), path_speed, 0.1 * path_speed);
}

TEST_F(RealDataTest, CitrThroughTheHardwarePathGivesWalkingSteps) {
  const std::vector<Track> tracks = LoadCitrPedestrians(
      DataDir() / "citr" / "vci_front" / "front_interaction_01_traj_ped_filtered.csv");
  std::vector<double> steps;
  int episodes = 0;
  for (const Track& t : tracks) {
    const HumanPath path = RunHardwarePath(t, {});
    EXPECT_EQ(path.positions.frame_rate_hz, 2.0);
    for (const HeadingAction& a : path.actions) {
      EXPECT_TRUE(a.defined);
      EXPECT_FALSE(a.interpolated);
      steps.push_back(a.step_m);
    }
    episodes += static_cast<int>(SplitEpisodes(path, {}, {}).size());
  }
  const double median_speed = Median(steps) * 2.0;  // 0.5 s per step
  EXPECT_GT(median_speed, 0.5);
  EXPECT_LT(median_speed, 2.5);
  EXPECT_GT(episodes, 0);
}

TEST_F(RealDataTest, EthUcyGoesThroughTheHardwarePathOnlyWhenInterpolationIsAsked) {
  const std::vector<Track> tracks = LoadEthUcy(DataDir() / "eth_ucy" / "crowds_zara01.txt");
  EXPECT_THAT(ResampleRefusal(tracks[0], {}), HasSubstr("2.5 Hz"));
  EXPECT_THROW(RunHardwarePath(tracks[0], {}), InvalidInput);
  HardwarePathOptions o;
  o.upsampling = Interpolation::kLinear;
  const HumanPath path = RunHardwarePath(tracks[0], o);
  EXPECT_EQ(path.positions.frame_rate_hz, 2.0);
  // 2 Hz samples are 0.5 s apart; the 2.5 Hz frames are 0.4 s apart.
  EXPECT_NEAR(path.positions.duration_s(), 0.5 * std::floor(tracks[0].duration_s() / 0.5 + 1e-9),
              1e-9);
  EXPECT_TRUE(std::any_of(path.actions.begin(), path.actions.end(),
                          [](const HeadingAction& a) { return a.interpolated; }));
}

TEST_F(RealDataTest, SummaryListsEveryPedestrianSource) {
  SummaryOptions options;
  options.path.upsampling = Interpolation::kLinear;
  const DataSummary s = SummarizeFolder(DataDir(), options);
  std::map<std::string, SourceSummary> by;
  for (const SourceSummary& src : s.sources) by[src.source] = src;
  ASSERT_EQ(s.sources.size(), 8u);  // 3 CITR settings, 5 ETH/UCY scenes
  EXPECT_EQ(by["citr/p2p_bi"].files, 8);
  EXPECT_EQ(by["citr/vci_front"].files, 4);
  EXPECT_EQ(by["citr/vci_lat_bi"].files, 10);
  EXPECT_EQ(by["eth_ucy/biwi_hotel"].tracks, 389);
  EXPECT_EQ(by["eth_ucy/students001"].tracks, 415);
  for (const SourceSummary& src : s.sources) {
    EXPECT_GT(src.usable_tracks, 0) << src.source;
    EXPECT_LE(src.usable_tracks, src.tracks) << src.source;
    EXPECT_GE(src.episodes, src.usable_tracks) << src.source;
    EXPECT_EQ(src.refused_files, 0) << src.source;
    // Interpolation is flagged on ETH/UCY only.
    EXPECT_EQ(src.interpolated_episodes > 0, src.source.starts_with("eth_ucy")) << src.source;
  }
  // Without interpolation the ETH/UCY files are refused, CITR is unaffected.
  const DataSummary plain = SummarizeFolder(DataDir(), {});
  EXPECT_EQ(plain.total.refused_files, 5);
  for (const SourceSummary& src : plain.sources) {
    if (src.source.starts_with("citr")) {
      EXPECT_EQ(src.episodes, by[src.source].episodes) << src.source;
    }
  }
}

}  // namespace
}  // namespace hindsight::tracks
