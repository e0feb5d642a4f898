#include "learned/predictor/model_config.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace hindsight::learned {

std::string ModelConfig::Validate() const {
  if (d_model < 8 || d_model > 4096)
    return fmt::format("d_model = {}: must be in [8, 4096]", d_model);
  if (heads < 1 || d_model % heads != 0)
    return fmt::format("heads = {}: must be >= 1 and divide d_model = {}", heads, d_model);
  if (layers < 0 || layers > 16) return fmt::format("layers = {}: must be in [0, 16]", layers);
  if (hidden < 8 || hidden > 8192) return fmt::format("hidden = {}: must be in [8, 8192]", hidden);
  if (decoder_layers < 2 || decoder_layers > 16)
    return fmt::format("decoder_layers = {}: must be in [2, 16]", decoder_layers);
  if (modes < 1 || modes > 64) return fmt::format("modes = {}: must be in [1, 64]", modes);
  if (horizon < 1 || horizon > 1000)
    return fmt::format("horizon = {}: must be in [1, 1000]", horizon);
  if (!(dt_s > 0.0 && std::isfinite(dt_s))) return fmt::format("dt_s = {}: must be > 0", dt_s);
  return "";
}

std::string ModelConfig::ToJson() const {
  nlohmann::ordered_json j = {{"d_model", d_model},
                              {"heads", heads},
                              {"layers", layers},
                              {"hidden", hidden},
                              {"decoder_layers", decoder_layers},
                              {"modes", modes},
                              {"horizon", horizon},
                              {"dt_s", dt_s}};
  return j.dump();
}

ModelConfig ModelConfig::FromJson(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ThrowInvalid("model config: not JSON ({})", e.what());
  }
  if (!j.is_object()) ThrowInvalid("model config: must be a JSON object");
  ModelConfig c;
  auto get_int = [&](const char* key, int* out) {
    if (!j.contains(key) || !j[key].is_number_integer())
      ThrowInvalid("model config: \"{}\" missing or not an integer", key);
    *out = j[key].get<int>();
  };
  get_int("d_model", &c.d_model);
  get_int("heads", &c.heads);
  get_int("layers", &c.layers);
  get_int("hidden", &c.hidden);
  get_int("decoder_layers", &c.decoder_layers);
  get_int("modes", &c.modes);
  get_int("horizon", &c.horizon);
  if (!j.contains("dt_s") || !j["dt_s"].is_number())
    ThrowInvalid("model config: \"dt_s\" missing or not a number");
  c.dt_s = j["dt_s"].get<double>();
  if (std::string e = c.Validate(); !e.empty()) ThrowInvalid("model config: {}", e);
  return c;
}

}  // namespace hindsight::learned
