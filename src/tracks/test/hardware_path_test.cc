#include "tracks/hardware_path.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/test/error_of.h"

namespace hindsight::tracks {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

Track Along(const std::vector<double>& x, std::vector<bool> observed = {}) {
  std::vector<Point2> p;
  for (double v : x) p.push_back({v, 0.0});
  return Track::FromSamples("t", 12.0, 0.0, p, observed);
}

Track Path(const std::vector<Point2>& p, std::vector<bool> observed = {}) {
  return Track::FromSamples("t", 2.0, 0.0, p, observed);
}

// A walk at constant velocity (vx, vy) m/s sampled at rate_hz for duration_s.
Track Walk(double rate_hz, double duration_s, double vx, double vy) {
  std::vector<Point2> p;
  const int n = static_cast<int>(std::floor(duration_s * rate_hz + 1e-9)) + 1;
  for (int i = 0; i < n; ++i) p.push_back({vx * i / rate_hz, vy * i / rate_hz});
  return Track::FromSamples("walk", rate_hz, 0.0, p);
}

TEST(HardwarePathOptionsTest, DefaultsAreTheHardwaresAndValid) {
  const HardwarePathOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.input_rate_hz, 12.0);
  EXPECT_EQ(o.action_rate_hz, 2.0);
  EXPECT_EQ(o.sma_window, 5);
  EXPECT_EQ(o.noise_stddev_m, 0.0);
  EXPECT_EQ(o.upsampling, Interpolation::kNone);
}

TEST(HardwarePathOptionsTest, EachBadFieldIsNamed) {
  HardwarePathOptions o;
  o.sma_window = 4;
  EXPECT_EQ(o.Validate(), "sma_window = 4: must be an odd number >= 1 (a centred window)");
  o = {};
  o.action_rate_hz = 20.0;
  EXPECT_EQ(o.Validate(),
            "action_rate_hz = 20: must be a finite number in (0, input_rate_hz = 12]");
  o = {};
  o.noise_stddev_m = -0.1;
  EXPECT_THAT(o.Validate(), HasSubstr("noise_stddev_m = -0.1"));
  o = {};
  o.input_rate_hz = NAN;
  EXPECT_THAT(o.Validate(), HasSubstr("input_rate_hz = nan"));
  o = {};
  o.stationary_step_m = -1.0;
  EXPECT_THAT(o.Validate(), HasSubstr("stationary_step_m = -1"));
  EXPECT_THAT(ErrorOf([&] {
                RunHardwarePath(Along({0, 1}), o);
              }),
              HasSubstr("hardware path: stationary_step_m = -1"));
}

TEST(MovingAverageTest, HandWorkedValuesWithSymmetricEdges) {
  // x = i^2. Window 3: (0), (0+1+4)/3, (1+4+9)/3, (4+9+16)/3, (16).
  const Track in = Along({0, 1, 4, 9, 16});
  const Track w3 = MovingAverage(in, 3);
  const double e3[] = {0, 5.0 / 3, 14.0 / 3, 29.0 / 3, 16};
  for (int j = 0; j < 5; ++j) EXPECT_DOUBLE_EQ(w3.position_m[j].x_m, e3[j]) << j;
  // Window 5: the middle averages all five (30 / 5); its neighbours shrink to 3.
  const Track w5 = MovingAverage(in, 5);
  const double e5[] = {0, 5.0 / 3, 6, 29.0 / 3, 16};
  for (int j = 0; j < 5; ++j) EXPECT_DOUBLE_EQ(w5.position_m[j].x_m, e5[j]) << j;
  // Window 1 changes nothing.
  for (int j = 0; j < 5; ++j)
    EXPECT_EQ(MovingAverage(in, 1).position_m[j].x_m, in.position_m[j].x_m);
}

TEST(MovingAverageTest, NeverAveragesAcrossAGap) {
  const Track in = Along({0, 1, 4, 0, 9, 16, 25}, {true, true, true, false, true, true, true});
  const Track out = MovingAverage(in, 5);
  const double e[] = {0, 5.0 / 3, 4, NAN, 9, 50.0 / 3, 25};
  for (int j = 0; j < 7; ++j) {
    if (j == 3) {
      EXPECT_FALSE(out.observed[3]);
      EXPECT_TRUE(std::isnan(out.position_m[3].x_m));
      continue;
    }
    EXPECT_DOUBLE_EQ(out.position_m[j].x_m, e[j]) << j;
  }
}

TEST(MovingAverageTest, ReproducesAConstantVelocityWalkExactlyEndsIncluded) {
  const Track in = Walk(12.0, 2.0, 1.3, -0.4);
  const Track out = MovingAverage(in, 5);
  for (std::size_t j = 0; j < in.size(); ++j) {
    EXPECT_NEAR(out.position_m[j].x_m, in.position_m[j].x_m, 1e-12);
    EXPECT_NEAR(out.position_m[j].y_m, in.position_m[j].y_m, 1e-12);
  }
}

TEST(MovingAverageTest, MarksSamplesWhoseWindowHeldAnInterpolatedOne) {
  Track in = Along({0, 1, 2, 3, 4, 5, 6});
  in.interpolated[3] = true;
  const Track out = MovingAverage(in, 5);  // windows: [0], [0,2], [0,4], [1,5], [2,6], [4,6], [6]
  EXPECT_EQ(out.interpolated, (std::vector<bool>{false, false, true, true, true, false, false}));
}

TEST(MovingAverageTest, RejectsEvenWindows) {
  EXPECT_THAT(ErrorOf([] { MovingAverage(Along({0, 1}), 2); }), HasSubstr("sma_window = 2"));
  EXPECT_THAT(ErrorOf([] { MovingAverage(Along({0, 1}), 0); }), HasSubstr("sma_window = 0"));
}

TEST(PositionNoiseTest, ZeroNoiseIsTheIdentity) {
  const Track in = Walk(12.0, 1.0, 1.0, 0.0);
  const Track out = AddPositionNoise(in, 0.0, 7);
  for (std::size_t i = 0; i < in.size(); ++i)
    EXPECT_EQ(out.position_m[i].x_m, in.position_m[i].x_m);
}

TEST(PositionNoiseTest, SeededNoiseReplaysAndHasTheRequestedSpread) {
  std::vector<bool> observed(2001, true);
  observed[1000] = false;
  const Track in = Track::FromSamples("t", 12.0, 0.0, std::vector<Point2>(2001), observed);
  const Track a = AddPositionNoise(in, 0.05, 42);
  const Track b = AddPositionNoise(in, 0.05, 42);
  const Track c = AddPositionNoise(in, 0.05, 43);
  double sum_sq = 0.0;
  int differs = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!in.observed[i]) {
      EXPECT_TRUE(std::isnan(a.position_m[i].x_m));  // unobserved stays unobserved
      continue;
    }
    EXPECT_EQ(a.position_m[i].x_m, b.position_m[i].x_m);  // bit for bit
    EXPECT_EQ(a.position_m[i].y_m, b.position_m[i].y_m);
    differs += a.position_m[i].x_m != c.position_m[i].x_m;
    sum_sq += a.position_m[i].x_m * a.position_m[i].x_m + a.position_m[i].y_m * a.position_m[i].y_m;
  }
  EXPECT_EQ(differs, 2000);
  EXPECT_NEAR(std::sqrt(sum_sq / 4000), 0.05, 0.005);  // 4000 draws: sd of the estimate ~1.1%
  EXPECT_THAT(ErrorOf([&] { AddPositionNoise(in, -1.0, 1); }), HasSubstr("noise_stddev_m = -1"));
}

TEST(HeadingsTest, StraightWalkAndATurn) {
  // East 1 m, east 1 m, then north 1 m, north 1 m.
  const std::vector<HeadingAction> a =
      HeadingsBetween(Path({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}}), 0.1);
  ASSERT_EQ(a.size(), 4u);
  const double expected[] = {0, 0, kPi / 2, kPi / 2};
  for (int k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(a[k].heading_rad, expected[k]) << k;
    EXPECT_DOUBLE_EQ(a[k].step_m, 1.0);
    EXPECT_TRUE(a[k].defined);
    EXPECT_FALSE(a[k].stationary);
    EXPECT_FALSE(a[k].interpolated);
  }
  // South-west diagonal.
  const std::vector<HeadingAction> d = HeadingsBetween(Path({{0, 0}, {-1, -1}}), 0.1);
  EXPECT_DOUBLE_EQ(d[0].heading_rad, -3 * kPi / 4);
  EXPECT_DOUBLE_EQ(d[0].step_m, std::sqrt(2.0));
  EXPECT_TRUE(HeadingsBetween(Path({{0, 0}}), 0.1).empty());
}

TEST(HeadingsTest, WalkingWestWrapsToPlusPiAndStaysInRange) {
  // Due west with dy = -0.0: atan2 gives -pi, the action is +pi.
  const std::vector<HeadingAction> w = HeadingsBetween(Path({{1, 0.0}, {0, -0.0}}), 0.1);
  EXPECT_EQ(w[0].heading_rad, kPi);
  // Just north and just south of west sit either side of the seam.
  const std::vector<HeadingAction> a = HeadingsBetween(Path({{0, 0}, {-1, 0.01}, {-2, 0.0}}), 0.1);
  EXPECT_NEAR(a[0].heading_rad, kPi - 0.01, 1e-4);
  EXPECT_NEAR(a[1].heading_rad, -kPi + 0.01, 1e-4);
  for (const HeadingAction& h : a) {
    EXPECT_GT(h.heading_rad, -kPi);
    EXPECT_LE(h.heading_rad, kPi);
  }
}

TEST(HeadingsTest, StandingStillKeepsThePreviousHeadingAndIsFlagged) {
  // North 1 m, a 2 cm shuffle east, then west 1 m.
  const std::vector<HeadingAction> a =
      HeadingsBetween(Path({{0, 0}, {0, 1}, {0.02, 1}, {-0.98, 1}}), 0.1);
  EXPECT_DOUBLE_EQ(a[1].heading_rad, kPi / 2);  // kept from action 0, not the shuffle's 0
  EXPECT_TRUE(a[1].stationary);
  EXPECT_TRUE(a[1].defined);
  EXPECT_DOUBLE_EQ(a[1].step_m, 0.02);
  EXPECT_DOUBLE_EQ(a[2].heading_rad, kPi);
  EXPECT_FALSE(a[2].stationary);
}

TEST(HeadingsTest, AStandingStartTakesTheFirstMovingHeading) {
  const std::vector<HeadingAction> a =
      HeadingsBetween(Path({{0, 0}, {0, 0}, {0.05, 0}, {0.05, -1}}), 0.1);
  EXPECT_DOUBLE_EQ(a[0].heading_rad, -kPi / 2);
  EXPECT_DOUBLE_EQ(a[1].heading_rad, -kPi / 2);
  EXPECT_TRUE(a[0].stationary && a[1].stationary && a[0].defined && a[1].defined);
  EXPECT_FALSE(a[2].stationary);
}

TEST(HeadingsTest, HeadingsAreNotCarriedAcrossGapsAndStandingRunsHaveNone) {
  // Moving east, a gap, then a run that never moves.
  const std::vector<HeadingAction> a =
      HeadingsBetween(Path({{0, 0}, {1, 0}, {9, 9}, {2, 0}, {2.01, 0}, {2.02, 0}},
                           {true, true, false, true, true, true}),
                      0.1);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_TRUE(a[0].defined);
  EXPECT_FALSE(a[1].defined);  // touches the gap
  EXPECT_FALSE(a[2].defined);
  EXPECT_TRUE(std::isnan(a[1].step_m));
  EXPECT_FALSE(a[3].defined);  // stationary with no moving step in its run
  EXPECT_FALSE(a[4].defined);
  EXPECT_TRUE(a[3].stationary && a[4].stationary);
  EXPECT_TRUE(std::isnan(a[3].heading_rad));
  EXPECT_NEAR(a[3].step_m, 0.01, 1e-12);
}

TEST(HardwarePathTest, A12HzWalkIsDecimatedExactlyTo2Hz) {
  // 1.2 m/s north-east for 5 s at 12 Hz: 11 positions 0.6 m apart.
  const double v = 1.2 / std::sqrt(2.0);
  const HumanPath path = RunHardwarePath(Walk(12.0, 5.0, v, v), {});
  ASSERT_EQ(path.positions.size(), 11u);
  ASSERT_EQ(path.actions.size(), 10u);
  EXPECT_EQ(path.positions.frame_rate_hz, 2.0);
  for (int k = 0; k < 11; ++k) {
    EXPECT_DOUBLE_EQ(path.positions.time_s[k], 0.5 * k);
    EXPECT_NEAR(path.positions.position_m[k].x_m, v * 0.5 * k, 1e-12);
  }
  for (const HeadingAction& a : path.actions) {
    EXPECT_NEAR(a.heading_rad, kPi / 4, 1e-12);
    EXPECT_NEAR(a.step_m, 0.6, 1e-12);
    EXPECT_TRUE(a.defined);
  }
}

TEST(HardwarePathTest, The2HzPositionsAreEverySixthSmoothedSample) {
  std::vector<Point2> p;
  for (int i = 0; i < 40; ++i) p.push_back({std::sin(0.3 * i), 0.1 * i * i});
  const Track in = Track::FromSamples("t", 12.0, 3.0, p);
  const Track smoothed = MovingAverage(in, 5);
  const HumanPath path = RunHardwarePath(in, {});
  ASSERT_EQ(path.positions.size(), 7u);  // 0, 6, ..., 36
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(path.positions.position_m[k].x_m, smoothed.position_m[6 * k].x_m);
    EXPECT_EQ(path.positions.position_m[k].y_m, smoothed.position_m[6 * k].y_m);
    EXPECT_EQ(path.positions.time_s[k], smoothed.time_s[0] + k / 2.0);
  }
}

TEST(HardwarePathTest, A30HzRecordingGoesThroughNearestFrames) {
  // 1.5 m/s east recorded at 29.97 Hz: every 12 Hz sample is within 16.7 ms,
  // i.e. 2.5 cm, of the walk; the SMA of a straight walk keeps it on the line.
  const HumanPath path = RunHardwarePath(Walk(29.97, 6.0, 1.5, 0.0), {});
  ASSERT_EQ(path.positions.size(), 12u);  // 0 .. 5.5 s
  for (std::size_t k = 0; k < path.positions.size(); ++k)
    EXPECT_NEAR(path.positions.position_m[k].x_m, 1.5 * 0.5 * k,
                1.5 * NearestFrameMaxErrorS(29.97));
  for (const HeadingAction& a : path.actions) EXPECT_NEAR(a.heading_rad, 0.0, 1e-12);
}

TEST(HardwarePathTest, SlowRecordingsNeedExplicitInterpolation) {
  const Track eth = Walk(2.5, 4.0, 0.0, 1.0);
  EXPECT_THAT(ErrorOf([&] { RunHardwarePath(eth, {}); }),
              HasSubstr("set upsampling = Interpolation::kLinear"));
  HardwarePathOptions o;
  o.upsampling = Interpolation::kLinear;
  const HumanPath path = RunHardwarePath(eth, o);
  ASSERT_EQ(path.positions.size(), 9u);
  for (const HeadingAction& a : path.actions) {
    EXPECT_NEAR(a.heading_rad, kPi / 2, 1e-12);
    EXPECT_NEAR(a.step_m, 0.5, 1e-12);  // interpolation of a straight walk is exact
  }
  // Only the 2 Hz samples at 0 and 4 s (the run's ends: unsmoothed, on a
  // 2.5 Hz frame) are measured; every other one is, or averages, an
  // interpolated sample, so every action is flagged.
  EXPECT_FALSE(path.positions.interpolated.front());
  EXPECT_FALSE(path.positions.interpolated.back());
  EXPECT_TRUE(path.positions.interpolated[4]);  // 2 s is on a frame, its SMA window is not
  for (const HeadingAction& a : path.actions) EXPECT_TRUE(a.interpolated);
}

TEST(HardwarePathTest, ASingleSampleHasNoActions) {
  const HumanPath path = RunHardwarePath(Track::FromSamples("one", 29.97, 4.0, {{1, 2}}), {});
  ASSERT_EQ(path.positions.size(), 1u);
  EXPECT_EQ(path.positions.position_m[0].x_m, 1.0);
  EXPECT_DOUBLE_EQ(path.positions.time_s[0], 4.0);
  EXPECT_TRUE(path.actions.empty());
}

TEST(HardwarePathTest, NoiseIsSmoothedAndReplays) {
  HardwarePathOptions o;
  o.noise_stddev_m = 0.03;
  o.noise_seed = 5;
  const Track walk = Walk(12.0, 10.0, 1.0, 0.0);
  const HumanPath a = RunHardwarePath(walk, o);
  const HumanPath b = RunHardwarePath(walk, o);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.actions.size(); ++k) {
    EXPECT_EQ(a.actions[k].heading_rad, b.actions[k].heading_rad);
    worst = std::max(worst, std::abs(a.actions[k].heading_rad));
  }
  // Raw 3 cm noise on 0.5 m steps gives heading errors of sd ~0.085 rad; the
  // SMA over 5 samples cuts that to ~0.04 rad (the unsmoothed run ends: ~0.07);
  // the worst of 20 steps stays well under 0.25 rad.
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(worst, 0.25);
}

}  // namespace
}  // namespace hindsight::tracks
