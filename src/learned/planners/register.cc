#include "learned/planners/register.h"

#include <memory>
#include <string>

#include "core/error.h"
#include "generative/sampler_registry.h"
#include "learned/planners/cvae.h"
#include "learned/planners/vqvae.h"

namespace hindsight::learned::planners {
namespace {

// "<prefix>:<checkpoint>" -> one Sampler loaded from the checkpoint.
void RegisterCheckpointSampler(const std::string& prefix,
                               std::shared_ptr<const JointSampler> (*open)(const std::string&)) {
  RegisterSampler(
      prefix, [prefix, open](const std::string& path) -> std::shared_ptr<const JointSampler> {
        if (path.empty())
          ThrowInvalid("{}: needs a checkpoint path, e.g. {}:{}.pt", prefix, prefix, prefix);
        return open(path);
      });
}

}  // namespace

void RegisterLearnedSamplers() {
  RegisterCheckpointSampler("vqvae", OpenVqVaeSampler);
  RegisterCheckpointSampler("cvae", OpenCvaeSampler);
}

}  // namespace hindsight::learned::planners
