// What the LibTorch plugin (core/plugin.h, src/learned/torch/) implements for
// this module: a table of plain function pointers, one per torch-backed
// function of vqvae.h and cvae.h, which call it. The plugin returns the table
// from its entry point kBackendEntry; the table's shape is part of the plugin
// ABI (core/plugin.h: bump its number when this changes).
#pragma once

#include <memory>
#include <span>
#include <string>

#include "generative/sampler.h"
#include "learned/planners/common.h"
#include "learned/planners/cvae.h"
#include "learned/planners/vqvae.h"

namespace hindsight::learned::planners {

struct Backend {
  VqVaeTrainReport (*train_vqvae)(std::span<const socialnav::SocialNavDemo> demos,
                                  const socialnav::SocialNavWorld& world,
                                  const VqVaeTrainOptions& options, const std::string& out_path,
                                  const EpochCallback& on_epoch);
  CvaeTrainReport (*train_cvae)(std::span<const perception::PerceptionDemo> demos,
                                const perception::PerceptionWorld& world,
                                const CvaeTrainOptions& options, const std::string& out_path,
                                const EpochCallback& on_epoch);
  std::shared_ptr<const JointSampler> (*open_vqvae)(const std::string& checkpoint_path);
  std::shared_ptr<const JointSampler> (*open_cvae)(const std::string& checkpoint_path);
};

/// The plugin's `extern "C" const Backend* hindsight_planners_backend()`.
inline constexpr const char* kBackendEntry = "hindsight_planners_backend";

/// The plugin's table (loads the plugin on first use). Throws Unavailable
/// (core/error.h) naming `feature` when there is no plugin.
const Backend& TorchBackend(const std::string& feature);

}  // namespace hindsight::learned::planners
