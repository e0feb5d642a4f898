#include "tracks/track.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/temp_dir_test_base.h"

namespace hindsight::tracks {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

class TrackFileTest : public hindsight::testing::TempDirTest {
 protected:
  TrackFileTest() : TempDirTest("hindsight-tracks") {}

  // Writes `text` to dir_/name and returns the path.
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
};

constexpr char kPedHeader[] = "id,frame,label,x_est,y_est,vx_est,vy_est\n";

TEST_F(TrackFileTest, CitrPedestriansAreGroupedByIdOnTheFrameGrid) {
  const std::string path = Write("ped.csv", std::string(kPedHeader) +
                                                "2,10,ped,5.0,6.0,0.0,-1.0\n"
                                                "1,100,ped,1.0,2.0,3.0,4.0\n"
                                                "1,101,ped,1.5,2.5,3.0,4.0\n"
                                                "1,103,ped,2.5,3.5,3.0,4.0\n");
  const std::vector<Track> tracks = LoadCitrPedestrians(path);
  ASSERT_EQ(tracks.size(), 2u);
  const Track& t = tracks[0];
  EXPECT_EQ(t.id, "1");
  EXPECT_EQ(t.source, TrackSource::kCitrPedestrian);
  EXPECT_EQ(t.source_file, path);
  EXPECT_EQ(t.frame_rate_hz, kCitrFrameRateHz);
  ASSERT_EQ(t.size(), 4u);  // frames 100..103, 102 missing
  EXPECT_DOUBLE_EQ(t.time_s[0], 100 / 29.97);
  EXPECT_DOUBLE_EQ(t.time_s[3], 103 / 29.97);
  EXPECT_EQ(t.observed, (std::vector<bool>{true, true, false, true}));
  EXPECT_EQ(t.num_observed(), 3u);
  EXPECT_EQ(t.interpolated, std::vector<bool>(4, false));
  EXPECT_TRUE(std::isnan(t.position_m[2].x_m));  // a gap is unobserved, not filled in
  EXPECT_EQ(t.position_m[3].x_m, 2.5);
  EXPECT_EQ(t.position_m[3].y_m, 3.5);
  EXPECT_DOUBLE_EQ(t.speed_mps[0], 5.0);  // |(3, 4)|
  EXPECT_DOUBLE_EQ(t.heading_rad[0], std::atan2(4.0, 3.0));
  EXPECT_DOUBLE_EQ(t.duration_s(), 3 / 29.97);
  EXPECT_EQ(t.Validate(), "");
  EXPECT_EQ(tracks[1].id, "2");
  EXPECT_EQ(tracks[1].size(), 1u);
  EXPECT_DOUBLE_EQ(tracks[1].heading_rad[0], -M_PI / 2);
}

TEST_F(TrackFileTest, CitrColumnsAreFoundByNameWithCrlfAndBlankLines) {
  const std::string path = Write("ped.csv",
                                 "frame,extra,id,label,y_est,x_est,vy_est,vx_est\r\n"
                                 "7,zz,3,ped,2.0,1.0,0,1\r\n"
                                 "\r\n"
                                 "8,zz,3,ped,2.5,1.5,0,1\r\n");
  const std::vector<Track> tracks = LoadCitrPedestrians(path);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, "3");
  EXPECT_EQ(tracks[0].position_m[1].x_m, 1.5);
  EXPECT_EQ(tracks[0].position_m[1].y_m, 2.5);
}

TEST_F(TrackFileTest, CitrVehicleKeepsRecordedHeadingAndSpeed) {
  const std::string path = Write("veh.csv",
                                 "id,frame,label,x_est,y_est,psi_est,vel_est\n"
                                 "1,5,veh,30.0,8.0,-3.08,3.97\n"
                                 "1,6,veh,29.9,8.0,-3.09,3.96\n");
  const std::vector<Track> tracks = LoadCitrVehicle(path);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].source, TrackSource::kCitrVehicle);
  EXPECT_EQ(tracks[0].heading_rad, (std::vector<double>{-3.08, -3.09}));
  EXPECT_EQ(tracks[0].speed_mps, (std::vector<double>{3.97, 3.96}));
  // A pedestrian file is not a vehicle file.
  const std::string ped = Write("ped.csv", std::string(kPedHeader) + "1,1,ped,0,0,0,0\n");
  EXPECT_THAT(ErrorOf([&] { LoadCitrVehicle(ped); }),
              HasSubstr(ped + ":1: missing column \"psi_est\""));
}

TEST_F(TrackFileTest, MalformedCitrFilesNameFileLineAndField) {
  struct Case {
    std::string text;
    std::string error;
  };
  const std::string h = kPedHeader;
  const Case cases[] = {
      {"id,frame,label,x_est,y_est,vx_est\n1,1,ped,0,0,0\n", ":1: missing column \"vy_est\""},
      {h + "1,1,ped,0,0,0,0\n1,2,ped,0,0,0\n", ":3: 6 fields, the header has 7"},
      {h + "1,1,ped,abc,0,0,0\n", ":2: field \"x_est\" = \"abc\": not a finite number"},
      {h + "1,1,ped,0,nan,0,0\n", ":2: field \"y_est\" = \"nan\": not a finite number"},
      {h + "1,1,ped,0,0,0,0\n1,2,ped,0,0,,0\n", ":3: field \"vx_est\" = \"\": not a finite number"},
      {h + "1.5,1,ped,0,0,0,0\n", ":2: field \"id\" = \"1.5\": not a non-negative integer"},
      {h + "1,-3,ped,0,0,0,0\n", ":2: field \"frame\" = \"-3\": not a non-negative integer"},
      {h + "1,1,veh,0,0,0,0\n", ":2: field \"label\" = \"veh\": expected \"ped\""},
      {h + "1,4,ped,0,0,0,0\n1,4,ped,1,0,0,0\n", ":3: agent 1 frame 4 repeats line 2"},
      {h, ": no data rows"},
      {"", ": empty file: expected a CSV header"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = Write("bad" + std::to_string(i++) + ".csv", c.text);
    std::string error;
    try {
      LoadCitrPedestrians(path);
    } catch (const InvalidInput& e) {
      error = e.what();
    }
    EXPECT_THAT(error, HasSubstr(path + c.error)) << c.text;
  }
}

TEST_F(TrackFileTest, MissingFilesAndFoldersAreIoErrors) {
  const std::string missing = (dir_ / "nope.csv").string();
  EXPECT_THROW(LoadCitrPedestrians(missing), IoError);
  EXPECT_THROW(LoadEthUcy(missing), IoError);
  EXPECT_THAT(ErrorOf([&] { LoadEthUcy(missing); }), HasSubstr(missing));
  EXPECT_THROW(LoadCitrVehicle(dir_), IoError);
  EXPECT_THAT(ErrorOf([&] { LoadCitrVehicle(dir_); }), HasSubstr("is a directory"));
}

TEST_F(TrackFileTest, EthUcyIsAt2_5HzAndKeepsGapsUnobserved) {
  const std::string path = Write("scene.txt",
                                 "0.0\t1.0\t1.41\t-5.68\n"
                                 "0.0\t2.0\t0.51\t-6.94\n"
                                 "10.0\t1.0\t1.61\t-5.48\n"
                                 "30.0\t1.0\t2.01\t-5.08\n"
                                 "20  2   0.61  -6.84\n");  // any blanks separate fields
  const std::vector<Track> tracks = LoadEthUcy(path);
  ASSERT_EQ(tracks.size(), 2u);
  const Track& t = tracks[0];
  EXPECT_EQ(t.id, "1");
  EXPECT_EQ(t.source, TrackSource::kEthUcy);
  EXPECT_DOUBLE_EQ(t.frame_rate_hz, 2.5);
  ASSERT_EQ(t.size(), 4u);  // frames 0, 10, (20), 30
  EXPECT_EQ(t.observed, (std::vector<bool>{true, true, false, true}));
  EXPECT_DOUBLE_EQ(t.time_s[1], 0.4);
  EXPECT_DOUBLE_EQ(t.time_s[3], 1.2);
  EXPECT_EQ(t.position_m[3].x_m, 2.01);
  EXPECT_TRUE(t.heading_rad.empty());
  EXPECT_TRUE(t.speed_mps.empty());
  const Track& u = tracks[1];  // frames 0 and 20: a gap of one step
  EXPECT_EQ(u.observed, (std::vector<bool>{true, false, true}));
  EXPECT_DOUBLE_EQ(u.time_s[2], 0.8);
}

TEST_F(TrackFileTest, MalformedEthUcyFilesNameFileAndLine) {
  struct Case {
    std::string text;
    std::string error;
  };
  const Case cases[] = {
      {"0\t1\t0\t0\n10\t1\t0\n", ":2: 3 fields: expected 4"},
      {"0\t1\t0\t0\t9\n", ":1: 5 fields: expected 4"},
      {"0\t1.5\t0\t0\n", ":1: field \"agent_id\" = \"1.5\": not a non-negative integer"},
      {"x\t1\t0\t0\n", ":1: field \"frame\" = \"x\": not a non-negative integer"},
      {"0\t1\t0\tinf\n", ":1: field \"y\" = \"inf\": not a finite number"},
      {"0\t1\t0\t0\n15\t1\t0\t0\n",
       ":2: agent 1 frame 15: frame ids must step by 10 (the agent's first frame is 0 at line 1)"},
      {"0\t1\t0\t0\n0\t1\t1\t1\n", ":2: agent 1 frame 0 repeats line 1"},
      {"\n\n", ": no data rows"},
      // Fuzz finding (issue 14): the grid of a far frame asked for 1.2 TB.
      {"0\t1\t0\t0\n10000000000\t1\t0\t0\n",
       ":2: agent 1 frame 10000000000: the track would span 1000000001 samples from frame 0 "
       "(line 1): at most 1000000 a track"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = Write("bad" + std::to_string(i++) + ".txt", c.text);
    std::string error;
    try {
      LoadEthUcy(path);
    } catch (const InvalidInput& e) {
      error = e.what();
    }
    EXPECT_THAT(error, HasSubstr(path + c.error)) << c.text;
  }
}

TEST(TrackTest, FromSamplesBuildsAUniformGrid) {
  const Track t = Track::FromSamples("h", 12.0, 1.0, {{0, 0}, {5, 5}, {1, 0}}, {true, false, true});
  EXPECT_EQ(t.source, TrackSource::kUser);
  EXPECT_EQ(t.Describe(), "track h");
  EXPECT_DOUBLE_EQ(t.time_s[2], 1.0 + 2.0 / 12.0);
  EXPECT_TRUE(std::isnan(t.position_m[1].y_m));  // an unobserved position is dropped
  EXPECT_EQ(t.Validate(), "");
}

TEST(TrackTest, FromSamplesRejectsBrokenInvariants) {
  EXPECT_THAT(ErrorOf([] { Track::FromSamples("h", 12.0, 0.0, {}); }), HasSubstr("no samples"));
  EXPECT_THAT(ErrorOf([] {
                Track::FromSamples("h", 0.0, 0.0, {{0, 0}});
              }),
              HasSubstr("frame_rate_hz = 0: must be a finite number > 0"));
  EXPECT_THAT(ErrorOf([] {
                Track::FromSamples("h", 1.0, 0.0, {{0, 0}, {1, 1}}, {true});
              }),
              HasSubstr("2 positions but 1 observed flags"));
  EXPECT_THAT(ErrorOf([] {
                Track::FromSamples("h", 1.0, 0.0, {{0, 0}, {1, 1}}, {true, false});
              }),
              HasSubstr("first and last samples must be observed"));
  EXPECT_THAT(ErrorOf([] {
                Track::FromSamples("h", 1.0, 0.0, {{0, NAN}});
              }),
              HasSubstr("sample 0 is observed but its position (0, nan) is not finite"));
}

TEST(TrackTest, ValidateCatchesAnUnevenGridAndMismatchedChannels) {
  Track t = Track::FromSamples("h", 2.0, 0.0, {{0, 0}, {1, 0}, {2, 0}});
  t.time_s[2] = 1.1;
  EXPECT_THAT(t.Validate(), HasSubstr("time_s[2] = 1.1: expected 1 on the uniform 2 Hz grid"));
  t.time_s[2] = 1.0;
  t.speed_mps = {1.0};
  EXPECT_THAT(t.Validate(), HasSubstr("3 samples but 0 headings and 1 speeds"));
  t.speed_mps.clear();
  t.interpolated.pop_back();
  EXPECT_THAT(t.Validate(), HasSubstr("sizes must match"));
  t.interpolated = {false, true, false};
  t.observed[1] = false;
  EXPECT_THAT(t.Validate(), HasSubstr("sample 1 is interpolated but not observed"));
}

TEST(TrackTest, SourceNames) {
  EXPECT_EQ(ToString(TrackSource::kCitrPedestrian), "citr_pedestrian");
  EXPECT_EQ(ToString(TrackSource::kCitrVehicle), "citr_vehicle");
  EXPECT_EQ(ToString(TrackSource::kEthUcy), "eth_ucy");
  EXPECT_EQ(ToString(TrackSource::kUser), "user");
}

}  // namespace
}  // namespace hindsight::tracks
