#include "socialnav/world/real_tracks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tracks/hardware_path.h"

namespace hindsight::socialnav {
namespace {

constexpr double kPi = std::numbers::pi;

// A 12 Hz recording of a pedestrian walking at 1.2 m/s in the recording's
// own frame: `straight_s` seconds along `direction_rad`, then turning by
// `turn_rad` (counter-clockwise positive) and walking on for 4 s.
tracks::Track Walk(double direction_rad, double straight_s, double turn_rad) {
  const double rate_hz = 12.0, speed_mps = 1.2;
  std::vector<Point2> p{{10.0, -4.0}};
  const int straight = static_cast<int>(std::lround(straight_s * rate_hz));
  for (int i = 0; i < straight + 48; ++i) {
    const double heading = direction_rad + (i < straight ? 0.0 : turn_rad);
    p.push_back({p.back().x_m + speed_mps / rate_hz * std::cos(heading),
                 p.back().y_m + speed_mps / rate_hz * std::sin(heading)});
  }
  return tracks::Track::FromSamples("walker", rate_hz, 0.0, p);
}

// The first episode of `track` placed into the default scene.
tracks::Episode FirstEpisode(const tracks::Track& track, const SocialNavWorld& world) {
  const tracks::HumanPath path = tracks::RunHardwarePath(track, {});
  const std::vector<tracks::Episode> episodes =
      tracks::SplitEpisodes(path, {}, SceneAnchorOf(world));
  EXPECT_FALSE(episodes.empty());
  return episodes.empty() ? tracks::Episode{} : episodes.front();
}

TEST(RealTracksTest, AnchorIsThePedestriansStartPose) {
  const SocialNavWorld world;
  const tracks::SceneAnchor anchor = SceneAnchorOf(world);
  EXPECT_EQ(anchor.human_start_m.x_m, 6.0);
  EXPECT_EQ(anchor.human_start_m.y_m, 0.0);
  EXPECT_EQ(anchor.straight_heading_rad, kPi);
}

TEST(RealTracksTest, AStraightWalkerReadsStraightWhateverItsRecordedDirection) {
  const SocialNavWorld world;
  for (double direction : {0.3, -2.0, 3.0}) {
    const tracks::Episode e = FirstEpisode(Walk(direction, 10.0, 0.0), world);
    ASSERT_EQ(e.headings_rad.size(), 6u);
    EXPECT_NEAR(world.BehaviorCue(e.headings_rad), 0.5, 1e-6) << direction;
    EXPECT_EQ(world.ClassifyHumanGoal(e.headings_rad), HumanGoal::kStraight);
  }
}

TEST(RealTracksTest, TurnsReadAsTheSideTheyTurnTo) {
  // Walking 1 s (the episode's history at 2 Hz), then turning by 0.5 rad
  // (29°): counter-clockwise is the pedestrian's left.
  const SocialNavWorld world;
  const tracks::Episode left = FirstEpisode(Walk(1.0, 1.0, 0.5), world);
  const tracks::Episode right = FirstEpisode(Walk(1.0, 1.0, -0.5), world);
  EXPECT_LT(world.BehaviorCue(left.headings_rad), 1.0 / 3);
  EXPECT_GT(world.BehaviorCue(right.headings_rad), 2.0 / 3);
  EXPECT_EQ(world.ClassifyHumanGoal(left.headings_rad), HumanGoal::kLeft);
  EXPECT_EQ(world.ClassifyHumanGoal(right.headings_rad), HumanGoal::kRight);
}

}  // namespace
}  // namespace hindsight::socialnav
