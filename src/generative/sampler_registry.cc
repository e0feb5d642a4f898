#include "generative/sampler_registry.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/spec_registry.h"

namespace hindsight {
namespace {

SpecRegistry<std::shared_ptr<const JointSampler>>& TheRegistry() {
  static SpecRegistry<std::shared_ptr<const JointSampler>> registry("sampler", {});
  return registry;
}

}  // namespace

std::shared_ptr<const JointSampler> MakeSampler(const std::string& spec) {
  if (spec.empty()) {
    std::vector<std::string> known = RegisteredSamplers();
    for (std::string& k : known) k += "<argument>";
    ThrowInvalid("sampler spec \"\": must name a sampler (known: {})", fmt::join(known, ", "));
  }
  // "<prefix>" alone is the family with an empty argument.
  const std::string full = spec.find(':') == std::string::npos ? spec + ":" : spec;
  std::shared_ptr<const JointSampler> sampler = TheRegistry().Make(full);
  HINDSIGHT_CHECK(sampler != nullptr);
  return sampler;
}

void RegisterSampler(const std::string& prefix, SamplerMaker maker) {
  TheRegistry().Register(prefix, std::move(maker));
}

std::vector<std::string> RegisteredSamplers() { return TheRegistry().Names(); }

}  // namespace hindsight
