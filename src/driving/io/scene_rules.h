// The rules a scene obeys before a reader accepts it or a store holds it:
// those of the log format (ValidateDeployment, driving/log/deployment.h) and the one
// that needs the reward registry, which the log module cannot see.
#pragma once

#include <string>

#include "driving/log/deployment.h"

namespace hindsight {

/// ValidateDeployment, then: `reward.name` is a registered reward and its
/// factory takes `reward.params` (no unknown parameter, every value in its
/// range). With both, every scene a reader accepts can be scored
/// (docs/reliability.md, "An accepted log is always scorable"). Throws
/// InvalidInput "<source>: scene "<id>": reward.params.w_x = 1: not a
/// parameter of reward "tpp" (known: ...)".
void ValidateScene(const Deployment& d, const std::string& source);

}  // namespace hindsight
