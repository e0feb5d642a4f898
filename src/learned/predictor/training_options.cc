// The torch-free half of training.h: the options' rules. The training
// itself is in the LibTorch plugin (src/learned/torch/training.cc).
#include <fmt/format.h>

#include <cmath>
#include <set>
#include <string>

#include "core/error.h"
#include "learned/predictor/training.h"

namespace hindsight::learned {

std::string LossWeights::Validate() const {
  for (auto [name, v] : {std::pair{"pred", pred}, {"cls", cls}, {"ec", ec}, {"div", div}})
    if (!(std::isfinite(v) && v >= 0.0))
      return fmt::format("loss.{} = {}: must be finite and >= 0", name, v);
  if (!(pred > 0.0)) return fmt::format("loss.pred = {}: must be > 0", pred);
  return "";
}

LossWeights LossWeights::Parse(const std::string& list) {
  const LossWeights defaults;
  LossWeights w;
  w.ec = w.div = 0.0;
  std::set<std::string> seen;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string term =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!seen.insert(term).second)
      ThrowInvalid("loss \"{}\": term \"{}\" listed twice", list, term);
    if (term == "ec") {
      w.ec = defaults.ec;
    } else if (term == "div") {
      w.div = defaults.div;
    } else if (term != "pred") {
      ThrowInvalid("loss \"{}\": unknown term \"{}\" (known: pred, div, ec)", list, term);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (seen.count("pred") == 0) ThrowInvalid("loss \"{}\": must include pred", list);
  return w;
}

std::string LossWeights::ToString() const {
  return fmt::format("pred={},cls={},ec={},div={}", pred, cls, ec, div);
}

std::string LoopOptions::Validate() const {
  if (epochs < 1 || epochs > 100000)
    return fmt::format("epochs = {}: must be in [1, 100000]", epochs);
  if (batch_size < 1 || batch_size > 65536)
    return fmt::format("batch_size = {}: must be in [1, 65536]", batch_size);
  if (!(lr > 0.0 && lr < 10.0)) return fmt::format("lr = {}: must be in (0, 10)", lr);
  if (!(grad_clip >= 0.0 && std::isfinite(grad_clip)))
    return fmt::format("grad_clip = {}: must be finite and >= 0", grad_clip);
  if (threads < 0) return fmt::format("threads = {}: must be >= 0", threads);
  return loss.Validate();
}

std::string TrainOptions::Validate() const {
  if (std::string e = model.Validate(); !e.empty()) return "model." + e;
  if (!(final_lr_fraction > 0.0 && final_lr_fraction <= 1.0))
    return fmt::format("final_lr_fraction = {}: must be in (0, 1]", final_lr_fraction);
  return LoopOptions::Validate();
}

std::string FineTuneOptions::Validate() const {
  if (unfreeze.empty()) return "unfreeze = \"\": must name at least one group";
  return LoopOptions::Validate();
}

}  // namespace hindsight::learned
