// The torch-free half of cvae.h: the config and options rules. The network,
// its training and the sampler are in the LibTorch plugin
// (src/learned/torch/cvae.cc).
#include "learned/planners/cvae.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace hindsight::learned::planners {

std::string CvaeConfig::Validate() const {
  if (horizon < 1 || horizon > 1000)
    return fmt::format("horizon = {}: must be in [1, 1000]", horizon);
  if (!std::isfinite(start_heading_rad))
    return fmt::format("start_heading_rad = {}: must be finite", start_heading_rad);
  if (latent_dim < 1 || latent_dim > 64)
    return fmt::format("latent_dim = {}: must be in [1, 64]", latent_dim);
  if (hidden < 4 || hidden > 4096) return fmt::format("hidden = {}: must be in [4, 4096]", hidden);
  return "";
}

std::string CvaeConfig::ToJson() const {
  nlohmann::ordered_json j = {{"horizon", horizon},
                              {"start_heading_rad", start_heading_rad},
                              {"latent_dim", latent_dim},
                              {"hidden", hidden}};
  return j.dump();
}

CvaeConfig CvaeConfig::FromJson(const std::string& json) {
  const ConfigReader r(json, "CvaeConfig");
  CvaeConfig c;
  c.horizon = r.Int("horizon");
  c.start_heading_rad = r.Number("start_heading_rad");
  c.latent_dim = r.Int("latent_dim");
  c.hidden = r.Int("hidden");
  if (const std::string e = c.Validate(); !e.empty()) ThrowInvalid("CvaeConfig.{}", e);
  return c;
}

std::string CvaeTrainOptions::Validate() const {
  if (std::string e = model.Validate(); !e.empty()) return "model." + e;
  if (std::string e = loop.Validate(); !e.empty()) return "loop." + e;
  if (!(std::isfinite(kl_weight) && kl_weight >= 0.0))
    return fmt::format("kl_weight = {}: must be finite and >= 0", kl_weight);
  return "";
}

}  // namespace hindsight::learned::planners
