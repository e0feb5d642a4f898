#include "tracks/resample.h"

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

// A track whose x coordinate is the source sample index, y its square.
Track IndexTrack(double rate_hz, int n, std::vector<bool> observed = {}) {
  std::vector<Point2> p;
  for (int i = 0; i < n; ++i) p.push_back({double(i), double(i) * i});
  return Track::FromSamples("t", rate_hz, 0.0, p, observed);
}

std::vector<double> Xs(const Track& t) {
  std::vector<double> x;
  for (const Point2& p : t.position_m) x.push_back(p.x_m);
  return x;
}

TEST(ResampleOptionsTest, DefaultsAreValidAndBadRatesAreNamed) {
  EXPECT_EQ(ResampleOptions{}.Validate(), "");
  EXPECT_EQ(ResampleOptions{}.rate_hz, 12.0);
  EXPECT_EQ(ResampleOptions{}.upsampling, Interpolation::kNone);
  EXPECT_EQ((ResampleOptions{-1.0}).Validate(), "rate_hz = -1: must be a finite number > 0");
  EXPECT_THAT(ErrorOf([] { Resample(IndexTrack(30, 5), {0.0}); }), HasSubstr("rate_hz = 0"));
}

TEST(ResampleTest, CitrReaches12HzByNearestFrames) {
  // 29.97 -> 12 Hz: output sample k sits at source index x = 2.4975 k:
  // 0, 2.4975, 4.995, 7.4925, 9.99, 12.4875 -> nearest 0, 2, 5, 7, 10, 12;
  // 14 frames (0 .. 13) hold six samples, 13 frames only five.
  EXPECT_EQ(Resample(IndexTrack(29.97, 13), {12.0}).size(), 5u);
  const Track out = Resample(IndexTrack(29.97, 14), {12.0});
  EXPECT_EQ(Xs(out), (std::vector<double>{0, 2, 5, 7, 10, 12}));
  EXPECT_EQ(out.frame_rate_hz, 12.0);
  EXPECT_EQ(out.interpolated, std::vector<bool>(6, false));
  for (std::size_t k = 0; k < out.size(); ++k) EXPECT_DOUBLE_EQ(out.time_s[k], k / 12.0);
  EXPECT_EQ(out.Validate(), "");
}

TEST(ResampleTest, NearestFrameTimeErrorIsAtMostHalfASourcePeriod) {
  // x = source time, so each output position tells which frame it came from.
  const int n = 3000;  // 100 s at 29.97 Hz
  std::vector<Point2> p;
  for (int i = 0; i < n; ++i) p.push_back({i / 29.97, 0.0});
  const Track out = Resample(Track::FromSamples("t", 29.97, 0.0, p), {12.0});
  const double bound = NearestFrameMaxErrorS(29.97);
  EXPECT_NEAR(bound, 0.016683, 1e-6);  // 16.7 ms
  double worst = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k)
    worst = std::max(worst, std::abs(out.position_m[k].x_m - out.time_s[k]));
  EXPECT_LE(worst, bound + 1e-12);
  EXPECT_GT(worst, 0.99 * bound);  // the bound is reached, not loose
  EXPECT_EQ(out.size(), static_cast<std::size_t>(std::floor((n - 1) / 29.97 * 12)) + 1);
}

TEST(ResampleTest, NearestFrameTiesGoToTheEarlierFrame) {
  // 3 -> 2 Hz: x = 1.5 k; k = 1 is exactly half-way between frames 1 and 2.
  EXPECT_EQ(Xs(Resample(IndexTrack(3.0, 4), {2.0})), (std::vector<double>{0, 1, 3}));
}

TEST(ResampleTest, AnUnobservedNearestFrameStaysUnobserved) {
  // 3 -> 1 Hz takes frames 0, 3, 6; frame 3 is missing and frames 2 and 4,
  // 1/3 s away, are not borrowed.
  const Track out =
      Resample(IndexTrack(3.0, 7, {true, true, true, false, true, true, true}), {1.0});
  EXPECT_EQ(out.observed, (std::vector<bool>{true, false, true}));
  EXPECT_TRUE(std::isnan(out.position_m[1].x_m));
  EXPECT_EQ(out.position_m[2].x_m, 6.0);
  // When the last output sample falls in a gap, it is dropped.
  const Track cut = Resample(IndexTrack(3.0, 5, {true, true, true, false, true}), {1.0});
  EXPECT_EQ(cut.size(), 1u);
  EXPECT_EQ(cut.Validate(), "");
}

TEST(ResampleTest, SameRateIsTheIdentity) {
  const Track in = IndexTrack(12.0, 9, {true, true, false, true, true, true, false, true, true});
  const Track out = Resample(in, {12.0});
  EXPECT_EQ(out.observed, in.observed);
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!in.observed[i]) continue;
    EXPECT_EQ(out.position_m[i].x_m, in.position_m[i].x_m);
    EXPECT_EQ(out.position_m[i].y_m, in.position_m[i].y_m);
    EXPECT_EQ(out.time_s[i], in.time_s[i]);
  }
}

TEST(ResampleTest, UpsamplingIsRefusedUnlessInterpolationIsRequested) {
  const Track eth = IndexTrack(2.5, 5);
  const std::string refusal = ResampleRefusal(eth, {12.0});
  EXPECT_THAT(refusal, HasSubstr("track t is recorded at 2.5 Hz, slower than the 12 Hz target"));
  EXPECT_THAT(refusal, HasSubstr("set upsampling = Interpolation::kLinear"));
  EXPECT_EQ(ErrorOf([&] { Resample(eth, {12.0}); }), refusal);
  EXPECT_THROW(Resample(eth, {12.0}), InvalidInput);
  EXPECT_EQ(ResampleRefusal(eth, {12.0, Interpolation::kLinear}), "");
  EXPECT_EQ(ResampleRefusal(IndexTrack(29.97, 5), {12.0}), "");  // downsampling: always fine
}

TEST(ResampleTest, LinearInterpolationGoldenValues) {
  // 2 -> 5 Hz: x = 0.4 k. p0 = (0, 0), p1 = (1, 0), p2 = (1, 2).
  const Track in = Track::FromSamples("t", 2.0, 10.0, {{0, 0}, {1, 0}, {1, 2}});
  const Track out = Resample(in, {5.0, Interpolation::kLinear});
  ASSERT_EQ(out.size(), 6u);
  const double x[] = {0, 0.4, 0.8, 1, 1, 1};
  const double y[] = {0, 0, 0, 0.4, 1.2, 2};
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(out.position_m[k].x_m, x[k], 1e-15) << k;
    EXPECT_NEAR(out.position_m[k].y_m, y[k], 1e-15) << k;
    EXPECT_DOUBLE_EQ(out.time_s[k], 10.0 + 0.2 * k);
  }
  // Samples on a source frame (k = 0 and 5) are copies, not interpolations.
  EXPECT_EQ(out.interpolated, (std::vector<bool>{false, true, true, true, true, false}));
  EXPECT_EQ(out.observed, std::vector<bool>(6, true));
}

TEST(ResampleTest, EthUcyTo12HzIsExactlyLinear) {
  // 2.5 -> 12 Hz: x = k * 2.5 / 12 = 5k / 24. k = 12 (t = 1 s) is half-way
  // between samples 2 and 3; k = 24 (t = 2 s) is sample 5 itself; k = 5 is
  // 1/24 of the way from sample 1 to sample 2.
  const Track out = Resample(IndexTrack(2.5, 6), {12.0, Interpolation::kLinear});
  ASSERT_EQ(out.size(), 25u);  // floor(5 * 12 / 2.5) + 1
  EXPECT_DOUBLE_EQ(out.position_m[12].x_m, 2.5);
  EXPECT_DOUBLE_EQ(out.position_m[12].y_m, 0.5 * 4 + 0.5 * 9);  // linear, not the square 6.25
  EXPECT_TRUE(out.interpolated[12]);
  EXPECT_EQ(out.position_m[24].x_m, 5.0);
  EXPECT_EQ(out.position_m[24].y_m, 25.0);
  EXPECT_FALSE(out.interpolated[24]);
  EXPECT_DOUBLE_EQ(out.position_m[5].y_m, 1.0 + (4.0 - 1.0) / 24.0);
  // Every sample lies on the chord of its two source samples.
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double x = out.position_m[k].x_m;
    const double i = std::min(std::floor(x), 4.0);
    EXPECT_NEAR(out.position_m[k].y_m, i * i + (x - i) * (2 * i + 1), 1e-12) << k;
    EXPECT_NEAR(x, 5.0 * k / 24.0, 1e-12) << k;
  }
}

TEST(ResampleTest, InterpolationNeverCrossesAGap) {
  // 2.5 Hz, sample 2 missing: output samples with x = 5k/24 strictly between
  // 1 and 3 (k = 5 .. 14) are unobserved; k = 4 and 15 are interpolated.
  const Track out =
      Resample(IndexTrack(2.5, 5, {true, true, false, true, true}), {12.0, Interpolation::kLinear});
  ASSERT_EQ(out.size(), 20u);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(out.observed[k], k < 5 || k > 14) << k;
  EXPECT_TRUE(out.interpolated[4]);
  EXPECT_TRUE(out.interpolated[15]);
  EXPECT_FALSE(out.interpolated[7]);  // unobserved, so not interpolated either
  EXPECT_EQ(out.Validate(), "");
}

TEST(ResampleTest, InterpolatedHeadingsWrapTheShortWayRound) {
  Track in = Track::FromSamples("t", 1.0, 0.0, {{0, 0}, {1, 0}});
  in.heading_rad = {3.0, -2.9};  // 0.38 rad apart across +-pi
  in.speed_mps = {1.0, 2.0};
  const Track out = Resample(in, {2.0, Interpolation::kLinear});
  ASSERT_EQ(out.size(), 3u);
  // Half-way the short way: 3.0 + (2 pi - 5.9) / 2 = pi + 0.05, wrapped to 0.05 - pi.
  EXPECT_NEAR(out.heading_rad[1], 0.05 - std::numbers::pi, 1e-12);
  EXPECT_DOUBLE_EQ(out.speed_mps[1], 1.5);
  EXPECT_EQ(out.heading_rad[2], -2.9);
}

TEST(ResampleTest, InvalidTracksAreRejected) {
  Track t = IndexTrack(30.0, 3);
  t.observed.pop_back();
  EXPECT_THAT(ErrorOf([&] { Resample(t, {12.0}); }), HasSubstr("sizes must match"));
}

TEST(InterpolationTest, NamesRoundTrip) {
  EXPECT_EQ(ParseInterpolation("none"), Interpolation::kNone);
  EXPECT_EQ(ParseInterpolation("linear"), Interpolation::kLinear);
  EXPECT_EQ(ToString(Interpolation::kLinear), "linear");
  EXPECT_EQ(ErrorOf([] { ParseInterpolation("cubic"); }),
            "interpolation = \"cubic\": expected \"none\" or \"linear\"");
}

}  // namespace
}  // namespace hindsight::tracks
