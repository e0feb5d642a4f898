// The scene templates, one file each in templates/. Adding a template: a new
// file templates/<name>.cc that defines
//   Scenario <Function>(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed)
// in hindsight::scenario_templates (scene_builder.h has what it builds with),
// one line in the list below, and the file in CMakeLists.txt. The list's order
// is the "default" suite's interleaving order: new templates go at the end, or
// every default suite's scenes change.
#include "driving/scenarios/registry.h"

namespace hindsight::scenario_templates {

#define HINDSIGHT_SCENARIO_TEMPLATES(X) \
  X("stopped_truck", StoppedTruck)      \
  X("intersection", Intersection)       \
  X("parked_cars", ParkedCars)          \
  X("lane_changes", LaneChanges)        \
  X("merge", Merge)                     \
  X("stop_and_go", StopAndGo)

#define HINDSIGHT_DECLARE_TEMPLATE(name, function) \
  Scenario function(Rng& rng, const SuiteOptions& o, std::uint64_t params_seed);
HINDSIGHT_SCENARIO_TEMPLATES(HINDSIGHT_DECLARE_TEMPLATE)
#undef HINDSIGHT_DECLARE_TEMPLATE

namespace {

#define HINDSIGHT_TEMPLATE_ENTRY(name, function) Template{name, &function},
constexpr Template kTemplates[] = {HINDSIGHT_SCENARIO_TEMPLATES(HINDSIGHT_TEMPLATE_ENTRY)};
#undef HINDSIGHT_TEMPLATE_ENTRY

}  // namespace

#undef HINDSIGHT_SCENARIO_TEMPLATES

std::span<const Template> Templates() { return kTemplates; }

}  // namespace hindsight::scenario_templates
