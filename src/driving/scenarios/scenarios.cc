// The scenario suite: options, scene ids and seeds, and the dispatch from a
// scene to its template (registry.cc lists the templates, templates/ holds
// one file each).
#include "driving/scenarios/scenarios.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"
#include "core/random.h"
#include "driving/scenarios/registry.h"

namespace hindsight {
namespace {

/// Random streams of a scene seed: the layout (road, placement, speeds,
/// roles) and the driver parameters (one sub-stream per human; replicates
/// r > 0 one stream of it each, ReplicateParamsSeed). The header documents
/// these values.
constexpr std::uint64_t kLayoutStream = 1;
constexpr std::uint64_t kParamsStream = 2;

// Index of template `name` in Templates(), -1 when none.
int TemplateIndex(const std::string& name) {
  const auto templates = scenario_templates::Templates();
  for (std::size_t i = 0; i < templates.size(); ++i) {
    if (name == templates[i].name) return static_cast<int>(i);
  }
  return -1;
}

void ThrowIfInvalid(const SuiteOptions& options) {
  if (const std::string why = options.Validate(); !why.empty())
    ThrowInvalid("scenario options: {}", why);
}

Scenario Build(int template_index, std::string id, std::uint64_t scene_seed,
               const SuiteOptions& options) {
  const scenario_templates::Template& t = scenario_templates::Templates()[template_index];
  Rng layout(DeriveSeed(scene_seed, kLayoutStream));
  Scenario s = t.build(layout, options, ReplicateParamsSeed(scene_seed, options.replicate));
  s.id = std::move(id);
  s.template_name = t.name;
  s.seed = scene_seed;
  s.duration_s = options.duration_s;
  s.dt_s = options.dt_s;
  s.replicate = options.replicate;
  return s;
}

}  // namespace

std::string SuiteOptions::Validate() const {
  const std::vector<std::string> suites = SuiteNames();
  if (std::find(suites.begin(), suites.end(), suite) == suites.end())
    return fmt::format("suite = \"{}\": unknown (known: {})", suite, fmt::join(suites, ", "));
  if (scenes < 1) return fmt::format("scenes = {}: must be >= 1", scenes);
  const std::vector<std::string> behaviors = BehaviorDistribution::Names();
  if (std::find(behaviors.begin(), behaviors.end(), behavior) == behaviors.end())
    return fmt::format("behavior = \"{}\": unknown (known: {})", behavior,
                       fmt::join(behaviors, ", "));
  if (!(std::isfinite(dt_s) && dt_s > 0))
    return fmt::format("dt_s = {}: must be finite and > 0", dt_s);
  if (!(std::isfinite(duration_s) && duration_s >= dt_s))
    return fmt::format("duration_s = {}: must be finite and >= dt_s = {}", duration_s, dt_s);
  if (replicate < 0) return fmt::format("replicate = {}: must be >= 0", replicate);
  return {};
}

std::uint64_t ReplicateParamsSeed(std::uint64_t scene_seed, int replicate) {
  if (replicate < 0) ThrowInvalid("replicate = {}: must be >= 0", replicate);
  const std::uint64_t params_seed = DeriveSeed(scene_seed, kParamsStream);
  if (replicate == 0) return params_seed;
  return DeriveSeed(params_seed, kReplicateStream + static_cast<std::uint64_t>(replicate));
}

std::vector<std::string> TemplateNames() {
  std::vector<std::string> names;
  for (const scenario_templates::Template& t : scenario_templates::Templates())
    names.emplace_back(t.name);
  return names;
}

std::vector<std::string> SuiteNames() {
  std::vector<std::string> names{"default"};
  for (const scenario_templates::Template& t : scenario_templates::Templates())
    names.emplace_back(t.name);
  return names;
}

std::string SuiteTemplate(const std::string& suite, int index) {
  if (index < 0) ThrowInvalid("scene index {}: must be >= 0", index);
  const auto templates = scenario_templates::Templates();
  if (suite == "default") return templates[index % static_cast<int>(templates.size())].name;
  if (TemplateIndex(suite) < 0)
    ThrowInvalid("suite = \"{}\": unknown (known: {})", suite, fmt::join(SuiteNames(), ", "));
  return suite;
}

std::string ScenarioId(const std::string& template_name, int index) {
  return fmt::format("{}-{:04d}", template_name, index);
}

Scenario MakeScenario(const SuiteOptions& options, int index) {
  ThrowIfInvalid(options);
  if (index < 0 || index >= options.scenes)
    ThrowInvalid("scene index {}: must be in [0, scenes = {})", index, options.scenes);
  const int t = TemplateIndex(SuiteTemplate(options.suite, index));
  return Build(t, ScenarioId(scenario_templates::Templates()[t].name, index),
               DeriveSeed(options.seed, static_cast<std::uint64_t>(index)), options);
}

Scenario MakeScenarioFromSeed(const std::string& id, std::uint64_t scene_seed,
                              const SuiteOptions& options) {
  ThrowIfInvalid(options);
  const std::size_t dash = id.rfind('-');
  const std::string name = dash == std::string::npos ? id : id.substr(0, dash);
  const std::string digits = dash == std::string::npos ? "" : id.substr(dash + 1);
  const int t = TemplateIndex(name);
  const bool numeric = !digits.empty() && std::all_of(digits.begin(), digits.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
  if (t < 0 || !numeric)
    ThrowInvalid("scene id \"{}\": expected \"<template>-<index>\" with a template of {}", id,
                 fmt::join(TemplateNames(), ", "));
  return Build(t, id, scene_seed, options);
}

std::vector<Scenario> MakeSuite(const SuiteOptions& options) {
  ThrowIfInvalid(options);
  std::vector<Scenario> scenes;
  scenes.reserve(static_cast<std::size_t>(options.scenes));
  for (int i = 0; i < options.scenes; ++i) scenes.push_back(MakeScenario(options, i));
  return scenes;
}

}  // namespace hindsight
