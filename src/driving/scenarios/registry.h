// Internal to the scenarios module: the scene templates by name, in the order
// the "default" suite interleaves them (the list is in registry.cc).
#pragma once

#include <cstdint>
#include <span>

#include "core/random.h"
#include "driving/scenarios/scenarios.h"

namespace hindsight::scenario_templates {

/// Builds one scene of a template: the layout (map, ego, humans and their
/// roles) drawn from `layout`, the driver parameters from `params_seed`
/// (SceneBuilder::Finish). The caller sets the id, seed, template name,
/// timing and replicate.
using TemplateFn = Scenario (*)(Rng& layout, const SuiteOptions& options,
                                std::uint64_t params_seed);

struct Template {
  const char* name;  ///< e.g. "stopped_truck"; also the scene ids' prefix
  TemplateFn build;
};

/// Every template, in TemplateNames() order.
std::span<const Template> Templates();

}  // namespace hindsight::scenario_templates
