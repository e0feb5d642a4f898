// The scenario suite of the driving study: six seeded scene templates
// (stopped_truck, intersection, parked_cars, lane_changes, merge,
// stop_and_go), each scene a generated road map in the world frame (m), the
// ego's start and route, and 6..20 human vehicles with drawn driver
// parameters; traffic replicates re-draw only the drivers. Every scene
// replays bit for bit from its seed. Reference: docs/scenarios.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"
#include "driving/map/road_map.h"
#include "driving/traffic/traffic.h"

namespace hindsight {

/// Which scenes a suite holds and how they are drawn.
struct SuiteOptions {
  /// One of SuiteNames(): "default" (every template, interleaved: scene i
  /// uses template i % 6 in TemplateNames() order) or a template name (every
  /// scene from that template).
  std::string suite = "default";
  int scenes = 96;                      ///< number of scenes, >= 1
  std::uint64_t seed = 1;               ///< suite seed; scene i's seed is DeriveSeed(seed, i)
  std::string behavior = "deployment";  ///< a BehaviorDistribution name ("source", "deployment")
  double duration_s = 20.0;             ///< scene length (s), finite, >= dt_s
  double dt_s = 0.1;                    ///< simulation step (s), finite, > 0
  /// Traffic replicate, >= 0: 0 = the scene as drawn; r > 0 re-draws every
  /// human's driver parameters with ReplicateParamsSeed(scene seed, r),
  /// keeping everything else.
  int replicate = 0;
  /// Empty when valid, else a message naming the field, its value and the
  /// rule, e.g. `scenes = 0: must be >= 1`.
  std::string Validate() const;
};

/// One scene: everything the closed loop needs to run it.
struct Scenario {
  std::string id;             ///< "<template>-<4-digit index>", e.g. "stopped_truck-0007"
  std::string template_name;  ///< one of TemplateNames()
  std::uint64_t seed = 0;     ///< the scene's own seed: MakeScenarioFromSeed replays it
  double duration_s = 20.0;   ///< scene length (s)
  double dt_s = 0.1;          ///< simulation step (s)
  RoadMap map;                ///< lanes with widths, limits, neighbours, successors
  State ego_start;            ///< on the first lane of ego_route, heading along it
  BoxSize ego_size{4.5, 1.9};
  /// Lane indices into map.lanes, each a successor of the previous; the
  /// first holds ego_start.
  std::vector<int> ego_route;
  double ego_speed_limit_mps = 13.9;  ///< speed limit of ego_route's first lane
  /// The human vehicles at t = 0 (ids "h00", "h01", ...), routes valid
  /// successor chains, driver parameters drawn; no two boxes (nor the ego's)
  /// within 1 m of each other (separating-axis gap).
  std::vector<Vehicle> humans;
  std::string behavior;  ///< the behavior distribution the parameters came from
  int replicate = 0;     ///< the traffic replicate (SuiteOptions::replicate) of the parameters
};

/// The stream of the replicate seeds (ASCII "REPLICAT"): replicate r > 0
/// draws from stream kReplicateStream + r of the scene's parameter seed.
inline constexpr std::uint64_t kReplicateStream = 0x5245504C49434154ULL;

/// The seed of the driver parameters of replicate `replicate` (>= 0) of the
/// scene with seed `scene_seed`: replicate 0 uses the scene's parameter
/// stream, P = DeriveSeed(scene_seed, 2) (the layout is stream 1); replicate
/// r > 0 uses DeriveSeed(P, kReplicateStream + r). Human i's parameters are
/// drawn from Rng(DeriveSeed(seed, i)). Throws InvalidInput for a negative
/// replicate.
std::uint64_t ReplicateParamsSeed(std::uint64_t scene_seed, int replicate);

/// The suites: "default", then one per template (TemplateNames() order).
std::vector<std::string> SuiteNames();

/// The templates, in the order "default" interleaves them: stopped_truck,
/// intersection, parked_cars, lane_changes, merge, stop_and_go.
std::vector<std::string> TemplateNames();

/// The template of scene `index` of suite `suite` (a SuiteNames() entry);
/// throws InvalidInput for an unknown suite or a negative index.
std::string SuiteTemplate(const std::string& suite, int index);

/// "<template>-<index, 4 digits zero padded>" (more digits past 9999).
std::string ScenarioId(const std::string& template_name, int index);

/// Scene `index` (0 <= index < options.scenes) of the suite: template
/// SuiteTemplate(options.suite, index), seed DeriveSeed(options.seed, index),
/// driver parameters of replicate options.replicate. Deterministic in
/// (options, index). Throws InvalidInput naming the field when options are
/// invalid (`scenario options: scenes = 0: must be >= 1`) or the index is out
/// of range.
Scenario MakeScenario(const SuiteOptions& options, int index);

/// The scene `id` ("<template>-<index>") drawn from its own seed with
/// options.behavior, replicate, duration_s and dt_s (options.suite, scenes
/// and seed are not used): MakeScenarioFromSeed(s.id, s.seed, options) == s for every
/// scene s = MakeScenario(options, i). Throws InvalidInput when the id names
/// no template or the options are invalid.
Scenario MakeScenarioFromSeed(const std::string& id, std::uint64_t scene_seed,
                              const SuiteOptions& options);

/// Every scene of the suite, in index order.
std::vector<Scenario> MakeSuite(const SuiteOptions& options);

}  // namespace hindsight
