#include "socialnav/world/register.h"

#include <memory>
#include <string>

#include "core/error.h"
#include "generative/sampler_registry.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav {
namespace {

void RequireNoArgument(const std::string& prefix, const std::string& argument) {
  if (!argument.empty())
    ThrowInvalid("sampler \"{}:{}\": {} takes no argument", prefix, argument, prefix);
}

}  // namespace

void RegisterRuleSamplers() {
  RegisterSampler("socialnav-rules", [](const std::string& argument) {
    RequireNoArgument("socialnav-rules", argument);
    return std::make_shared<const SocialNavRuleSampler>();
  });
}

}  // namespace hindsight::socialnav
