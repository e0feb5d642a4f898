#include "tracks/episode.h"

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

HumanPath PathOf(const std::vector<Point2>& p, std::vector<bool> observed = {}) {
  HumanPath path;
  path.positions = Track::FromSamples("h", 2.0, 0.0, p, observed);
  path.actions = HeadingsBetween(path.positions, 0.1);
  return path;
}

// n positions walking north from (10, 20), 0.6 m per step.
std::vector<Point2> North(int n) {
  std::vector<Point2> p;
  for (int i = 0; i < n; ++i) p.push_back({10.0, 20.0 + 0.6 * i});
  return p;
}

TEST(RigidTransformTest, AligningMapsPositionAndDirection) {
  // From (1, 1) facing north to the origin facing east: a quarter turn clockwise.
  const RigidTransform2 t = RigidTransform2::Aligning({1, 1}, kPi / 2, {0, 0}, 0.0);
  EXPECT_DOUBLE_EQ(t.rotation_rad, -kPi / 2);
  const Point2 start = t.Apply({1, 1});
  EXPECT_NEAR(start.x_m, 0.0, 1e-15);
  EXPECT_NEAR(start.y_m, 0.0, 1e-15);
  const Point2 ahead = t.Apply({1, 2});  // one metre ahead -> one metre along +x
  EXPECT_NEAR(ahead.x_m, 1.0, 1e-15);
  EXPECT_NEAR(ahead.y_m, 0.0, 1e-15);
  const Point2 left = t.Apply({0, 1});  // one metre to the left -> +y
  EXPECT_NEAR(left.x_m, 0.0, 1e-15);
  EXPECT_NEAR(left.y_m, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(t.ApplyToHeading(kPi), kPi / 2);
  EXPECT_DOUBLE_EQ(t.ApplyToHeading(-kPi / 2), kPi);  // wrapped into (-pi, pi]
}

TEST(EpisodeOptionsTest, DefaultsAreValidAndBadFieldsNamed) {
  const EpisodeOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.num_actions, 6);
  EXPECT_EQ(o.history_actions, 2);
  EpisodeOptions bad;
  bad.num_actions = 0;
  EXPECT_EQ(bad.Validate(), "num_actions = 0: must be >= 1");
  bad = {};
  bad.history_actions = 0;
  EXPECT_THAT(bad.Validate(), HasSubstr("history_actions = 0"));
  bad = {};
  bad.stride_actions = 0;
  EXPECT_THAT(bad.Validate(), HasSubstr("stride_actions = 0"));
  bad = {};
  bad.min_history_displacement_m = -1;
  EXPECT_THAT(bad.Validate(), HasSubstr("min_history_displacement_m = -1"));
  EXPECT_THAT(ErrorOf([&] { SplitEpisodes(PathOf(North(20)), bad, {}); }),
              HasSubstr("episodes: min_history_displacement_m"));
}

TEST(EpisodeTest, AStraightWalkIsAlignedWithTheScenesStraightDirection) {
  // 20 positions: starts s = 2 and 8 fit 2 + 6 actions (s + 6 <= 19); 14 does not.
  const SceneAnchor anchor{{-3.0, 1.0}, 0.0};
  const std::vector<Episode> e = SplitEpisodes(PathOf(North(20)), {}, anchor);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].start_index, 2);
  EXPECT_EQ(e[1].start_index, 8);
  EXPECT_DOUBLE_EQ(e[1].start_time_s, 4.0);
  EXPECT_EQ(e[0].track_id, "h");
  EXPECT_DOUBLE_EQ(e[0].initial_direction_rad, kPi / 2);
  ASSERT_EQ(e[0].positions_m.size(), 7u);
  ASSERT_EQ(e[0].history_positions_m.size(), 3u);
  ASSERT_EQ(e[0].headings_rad.size(), 6u);
  ASSERT_EQ(e[0].history_headings_rad.size(), 2u);
  EXPECT_EQ(e[0].positions_m[0].x_m, -3.0);  // exactly the anchor
  EXPECT_EQ(e[0].positions_m[0].y_m, 1.0);
  for (int k = 0; k <= 6; ++k) {
    EXPECT_NEAR(e[0].positions_m[k].x_m, -3.0 + 0.6 * k, 1e-12) << k;
    EXPECT_NEAR(e[0].positions_m[k].y_m, 1.0, 1e-12) << k;
  }
  EXPECT_NEAR(e[0].history_positions_m[0].x_m, -4.2, 1e-12);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(e[0].headings_rad[k], 0.0, 1e-12);
    EXPECT_NEAR(e[0].steps_m[k], 0.6, 1e-12);
  }
  EXPECT_EQ(e[0].num_stationary, 0);
  EXPECT_FALSE(e[0].interpolated);
}

TEST(EpisodeTest, ALeftTurnShowsAsHeadingsAboveStraight) {
  // North for 3 steps, then west for 6: relative to the way they came, the
  // human turns left by a quarter turn. Scene "straight" = -pi/2 (south).
  std::vector<Point2> p = North(4);
  for (int i = 1; i <= 6; ++i) p.push_back({10.0 - 0.6 * i, p[3].y_m});
  const std::vector<Episode> e = SplitEpisodes(PathOf(p), {}, {{0.0, 0.0}, -kPi / 2});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].start_index, 2);
  const double expected[] = {-kPi / 2, 0, 0, 0, 0, 0};  // straight, then 90 degrees left
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(e[0].headings_rad[k], expected[k], 1e-12) << k;
  EXPECT_NEAR(e[0].positions_m[1].x_m, 0.0, 1e-12);
  EXPECT_NEAR(e[0].positions_m[1].y_m, -0.6, 1e-12);
  EXPECT_NEAR(e[0].positions_m[6].x_m, 3.0, 1e-12);  // 5 steps east of (0, -0.6)
  EXPECT_NEAR(e[0].positions_m[6].y_m, -0.6, 1e-12);
}

TEST(EpisodeTest, GapsAndStandingHistoriesAreSkipped) {
  // A gap at index 5 rules out every window that holds it.
  std::vector<bool> observed(20, true);
  observed[5] = false;
  const std::vector<Episode> gap = SplitEpisodes(PathOf(North(20), observed), {}, {});
  ASSERT_EQ(gap.size(), 1u);
  EXPECT_EQ(gap[0].start_index, 8);  // needs 6 .. 14 observed
  // A human standing for the first 4 positions: no direction until the
  // history chord reaches 0.2 m.
  std::vector<Point2> p(4, Point2{1, 1});
  for (int i = 1; i <= 10; ++i) p.push_back({1.0 + 0.6 * i, 1.0});
  const std::vector<Episode> standing = SplitEpisodes(PathOf(p), {}, {});
  ASSERT_FALSE(standing.empty());
  EXPECT_EQ(standing[0].start_index, 4);  // chord from p2 = p3 to p4: 0.6 m
  EXPECT_EQ(standing[0].num_stationary, 0);
  EXPECT_TRUE(SplitEpisodes(PathOf(std::vector<Point2>(20, Point2{1, 1})), {}, {}).empty());
}

TEST(EpisodeTest, StationaryActionsInsideAnEpisodeAreCountedAndFlagged) {
  std::vector<Point2> p = North(5);
  p.push_back(p.back());  // a pause of one step
  for (int i = 1; i <= 4; ++i) p.push_back({10.0, p[4].y_m + 0.6 * i});
  const std::vector<Episode> e = SplitEpisodes(PathOf(p), {}, {});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].num_stationary, 1);
  EXPECT_TRUE(e[0].stationary[2]);                // action 4 of the path
  EXPECT_NEAR(e[0].headings_rad[2], 0.0, 1e-12);  // the kept heading: straight
}

TEST(EpisodeTest, StrideAndInterpolationOptions) {
  EpisodeOptions every;
  every.stride_actions = 1;
  // 20 positions, H = 2, N = 6: starts 2 .. 13.
  EXPECT_EQ(SplitEpisodes(PathOf(North(20)), every, {}).size(), 12u);
  HumanPath path = PathOf(North(20));
  path.positions.interpolated[10] = true;
  EXPECT_EQ(SplitEpisodes(path, {}, {})[1].interpolated, true);
  EpisodeOptions measured;
  measured.allow_interpolated = false;
  const std::vector<Episode> e = SplitEpisodes(path, measured, {});
  ASSERT_EQ(e.size(), 2u);  // windows [s - 2, s + 6] that miss index 10
  EXPECT_EQ(e[0].start_index, 2);
  EXPECT_EQ(e[1].start_index, 13);
}

TEST(EpisodeTest, ShortPathsHaveNoEpisodesAndMismatchedPathsAreRejected) {
  EXPECT_TRUE(SplitEpisodes(PathOf(North(8)), {}, {}).empty());  // needs 9 positions
  EXPECT_EQ(SplitEpisodes(PathOf(North(9)), {}, {}).size(), 1u);
  HumanPath broken = PathOf(North(9));
  broken.actions.pop_back();
  EXPECT_THAT(ErrorOf([&] { SplitEpisodes(broken, {}, {}); }),
              HasSubstr("9 positions but 7 actions: expected 8"));
}

}  // namespace
}  // namespace hindsight::tracks
