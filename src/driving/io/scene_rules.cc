#include "driving/io/scene_rules.h"

#include <fmt/format.h>

#include "driving/reward/reward.h"

namespace hindsight {

void ValidateScene(const Deployment& d, const std::string& source) {
  ValidateDeployment(d, source);
  const std::string where = source.empty() ? fmt::format("scene \"{}\"", d.scene)
                                           : fmt::format("{}: scene \"{}\"", source, d.scene);
  CreateReward(d.reward.name, d.reward.params, where);  // throws when it cannot be built
}

}  // namespace hindsight
