// The learned predictor's hyper-parameters (torch-free, stored in every
// checkpoint as JSON so a model file describes itself).
#pragma once

#include <string>

namespace hindsight::learned {

struct ModelConfig {
  int d_model = 128;       ///< token width
  int heads = 4;           ///< attention heads (divides d_model)
  int layers = 2;          ///< transformer layers over the agent tokens
  int hidden = 256;        ///< width of the encoders' and decoder's hidden layers
  int decoder_layers = 4;  ///< linear layers of the future decoder (>= 2)
  int modes = 6;           ///< K joint modes
  int horizon = 30;        ///< H predicted steps
  double dt_s = 0.1;       ///< the step the model predicts at (a scene must match it)
  /// Empty when valid, else "heads = 5: must divide d_model = 128".
  std::string Validate() const;
  std::string ToJson() const;
  /// Parses ToJson's output; throws InvalidInput naming the bad key.
  static ModelConfig FromJson(const std::string& json);
};

}  // namespace hindsight::learned
