#include "socialnav/world/real_tracks.h"

namespace hindsight::socialnav {

tracks::SceneAnchor SceneAnchorOf(const SocialNavWorld& world) {
  const Pose2& start = world.options().human_start;
  return {start.position(), start.heading_rad};
}

}  // namespace hindsight::socialnav
