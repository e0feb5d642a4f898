// Generative planners by name ("spec"), as driving/prediction/registry.h names
// predictors, so the CLI and the logs name a sampler with one string. The
// generative module has no built-in sampler; the modules that implement them
// register their families at start-up:
//   socialnav: "socialnav-rules:" and "perception-rules:" (empty argument),
//   genplan:   "vqvae:<checkpoint>" and "cvae:<checkpoint>".
// A sampler is immutable and thread-safe (sampler.h), so one instance serves
// every worker.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "generative/sampler.h"

namespace hindsight {

/// Makes the sampler `spec` names ("<prefix>:<argument>", split at the first
/// ':'; "<prefix>" alone means an empty argument). Throws InvalidInput for an
/// unknown prefix, `unknown sampler "x" (known: socialnav-rules:<argument>,
/// vqvae:<argument>)`, and whatever the family's maker throws (a missing
/// checkpoint is an IoError, a broken one an InvalidInput).
std::shared_ptr<const JointSampler> MakeSampler(const std::string& spec);

/// Makes a sampler from the argument of a spec.
using SamplerMaker =
    std::function<std::shared_ptr<const JointSampler>(const std::string& argument)>;

/// Registers the family "<prefix>:<argument>" (prefix non-empty, no ':';
/// else InvalidInput). Registering again replaces the maker.
void RegisterSampler(const std::string& prefix, SamplerMaker maker);

/// The registered families, sorted, each as "<prefix>:".
std::vector<std::string> RegisteredSamplers();

}  // namespace hindsight
