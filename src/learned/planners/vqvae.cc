// The torch-free half of vqvae.h: the config and options rules. The network,
// its training and the sampler are in the LibTorch plugin
// (src/learned/torch/vqvae.cc).
#include "learned/planners/vqvae.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace hindsight::learned::planners {
namespace {

// "<field> = <value>: <rule>".
std::string Broken(const char* field, double value, const char* rule) {
  return fmt::format("{} = {}: {}", field, value, rule);
}

}  // namespace

std::string VqVaeConfig::Validate() const {
  if (horizon < 1 || horizon > 1000)
    return fmt::format("horizon = {}: must be in [1, 1000]", horizon);
  if (!std::isfinite(robot_start_heading_rad))
    return Broken("robot_start_heading_rad", robot_start_heading_rad, "must be finite");
  if (!std::isfinite(human_start_heading_rad))
    return Broken("human_start_heading_rad", human_start_heading_rad, "must be finite");
  if (num_codes < 1 || num_codes > 64)
    return fmt::format("num_codes = {}: must be in [1, 64]", num_codes);
  if (latent_dim < 1 || latent_dim > 256)
    return fmt::format("latent_dim = {}: must be in [1, 256]", latent_dim);
  if (hidden < 4 || hidden > 4096) return fmt::format("hidden = {}: must be in [4, 4096]", hidden);
  if (!(std::isfinite(code_noise_stddev) && code_noise_stddev >= 0.0 && code_noise_stddev <= 1.0))
    return Broken("code_noise_stddev", code_noise_stddev, "must be finite, in [0, 1]");
  return "";
}

std::string VqVaeConfig::ToJson() const {
  nlohmann::ordered_json j = {{"horizon", horizon},
                              {"robot_start_heading_rad", robot_start_heading_rad},
                              {"human_start_heading_rad", human_start_heading_rad},
                              {"num_codes", num_codes},
                              {"latent_dim", latent_dim},
                              {"hidden", hidden},
                              {"code_noise_stddev", code_noise_stddev}};
  return j.dump();
}

VqVaeConfig VqVaeConfig::FromJson(const std::string& json) {
  const ConfigReader r(json, "VqVaeConfig");
  VqVaeConfig c;
  c.horizon = r.Int("horizon");
  c.robot_start_heading_rad = r.Number("robot_start_heading_rad");
  c.human_start_heading_rad = r.Number("human_start_heading_rad");
  c.num_codes = r.Int("num_codes");
  c.latent_dim = r.Int("latent_dim");
  c.hidden = r.Int("hidden");
  c.code_noise_stddev = r.Number("code_noise_stddev");
  if (const std::string e = c.Validate(); !e.empty()) ThrowInvalid("VqVaeConfig.{}", e);
  return c;
}

std::string VqVaeTrainOptions::Validate() const {
  if (std::string e = model.Validate(); !e.empty()) return "model." + e;
  if (std::string e = loop.Validate(); !e.empty()) return "loop." + e;
  if (!(std::isfinite(codebook_weight) && codebook_weight >= 0.0))
    return Broken("codebook_weight", codebook_weight, "must be finite and >= 0");
  if (!(std::isfinite(commitment_weight) && commitment_weight >= 0.0))
    return Broken("commitment_weight", commitment_weight, "must be finite and >= 0");
  if (!(std::isfinite(prior_weight) && prior_weight > 0.0))
    return Broken("prior_weight", prior_weight, "must be finite and > 0");
  if (!(std::isfinite(encoder_lr_scale) && encoder_lr_scale >= 0.0 && encoder_lr_scale <= 1.0))
    return Broken("encoder_lr_scale", encoder_lr_scale, "must be finite, in [0, 1]");
  if (warmup_epochs < 0 || warmup_epochs > 100000)
    return fmt::format("warmup_epochs = {}: must be in [0, 100000]", warmup_epochs);
  if (kmeans_restarts < 1 || kmeans_restarts > 1000)
    return fmt::format("kmeans_restarts = {}: must be in [1, 1000]", kmeans_restarts);
  return "";
}

}  // namespace hindsight::learned::planners
