// Real pedestrian tracks (tracks/) in the social-navigation world: where the
// scene puts a real pedestrian, and the hardware's reading of a placed episode.
//
//   tracks::RunHardwarePath (12 Hz -> SMA -> 2 Hz headings)
//     -> tracks::SplitEpisodes(path, options, SceneAnchorOf(world))
//     -> world.BehaviorCue(episode.headings_rad)          δ, as on the hardware
//        world.ClassifyHumanGoal(episode.headings_rad)     where the person went
//
// The anchor's straight direction is the pedestrian's start heading, the
// reference of SocialNavWorld::BehaviorCue: a real person who keeps walking
// the way they came gets δ near the cue of the nominal straight pedestrian.
#pragma once

#include "socialnav/world/world.h"
#include "tracks/episode.h"

namespace hindsight::socialnav {

/// The scene anchor of `world` for tracks::SplitEpisodes: the pedestrian's
/// start position and start heading.
tracks::SceneAnchor SceneAnchorOf(const SocialNavWorld& world);

}  // namespace hindsight::socialnav
