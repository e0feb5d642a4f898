#include "genplan/register.h"

#include <memory>
#include <string>

#include "core/error.h"
#include "generative/sampler_registry.h"
#include "genplan/cvae.h"
#include "genplan/vqvae.h"

namespace hindsight::genplan {
namespace {

// "<prefix>:<checkpoint>" -> one Sampler loaded from the checkpoint.
template <typename Sampler>
void RegisterCheckpointSampler(const std::string& prefix) {
  RegisterSampler(prefix, [prefix](const std::string& path) -> std::shared_ptr<const JointSampler> {
    if (path.empty())
      ThrowInvalid("{}: needs a checkpoint path, e.g. {}:{}.pt", prefix, prefix, prefix);
    return std::make_shared<const Sampler>(path);
  });
}

}  // namespace

void RegisterLearnedSamplers() {
  RegisterCheckpointSampler<VqVaeSampler>("vqvae");
  RegisterCheckpointSampler<CvaeSampler>("cvae");
}

}  // namespace hindsight::genplan
