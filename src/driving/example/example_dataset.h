// The built-in example deployment: a small, plausible synthetic dataset of
// highway scenes so that a new user sees scoring work in seconds, and the
// large synthetic store of the scoring benchmark.
//
// This is not the driving simulator (that is src/sim, with reactive traffic).
// Humans follow scripted manoeuvres (cruise, brake, cut in, stand still); the
// ego runs a one-stage sampling planner: a grid of (lateral target,
// acceleration) candidates, scored with the `tpp` reward under three
// predicted modes per human (keep going, brake, change lane) and executed by
// expected reward. The predictor is usually right and is wrong exactly when a
// human starts a manoeuvre it gave little probability, which is what makes
// some scenes high-regret and most low. `predicted_rewards` (for TRFD) are
// 20 equally weighted joint samples, shared among the joint modes in
// proportion to their probability.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "driving/log/deployment.h"

namespace hindsight {

struct ExampleOptions {
  int scenes = 8;              ///< number of scenes
  double duration_s = 10.0;    ///< length of each scene
  double dt_s = 0.1;           ///< simulation step
  int replan_every_steps = 5;  ///< replanning period in steps (0.5 s)
  int candidates = 25;         ///< K, candidate ego trajectories per replan
  int horizon = 30;            ///< H, rows per candidate (3 s)
  int humans = 6;              ///< human vehicles per scene
  int lanes = 3;               ///< lanes of the road
  std::uint64_t seed = 1;      ///< scene i uses seed + i

  /// Empty when valid, else what is wrong ("candidates = 0: must be >= 1").
  std::string Validate() const;
};

/// The scene template of scene `index` ("cruise", "braking-lead", "cut-in",
/// "stopped-truck", in turn) and its id, e.g. "cut-in-0002".
std::string ExampleSceneId(int index);

/// Generates scene `index` of the example dataset: deterministic in
/// (options, index), bit for bit. Throws InvalidInput when options are invalid.
Deployment MakeExampleScene(const ExampleOptions& options, int index);

}  // namespace hindsight
