#include "perception/register.h"

#include <memory>
#include <string>

#include "core/error.h"
#include "generative/sampler_registry.h"
#include "perception/world.h"

namespace hindsight::perception {

void RegisterRuleSamplers() {
  RegisterSampler("perception-rules", [](const std::string& argument) {
    if (!argument.empty())
      ThrowInvalid("sampler \"perception-rules:{}\": perception-rules takes no argument", argument);
    return std::make_shared<const PerceptionRuleSampler>();
  });
}

}  // namespace hindsight::perception
