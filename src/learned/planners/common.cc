#include "learned/planners/common.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "core/types.h"

namespace hindsight::learned::planners {

std::string TrainLoopOptions::Validate() const {
  if (epochs < 1 || epochs > 100000)
    return fmt::format("epochs = {}: must be in [1, 100000]", epochs);
  if (batch_size < 1 || batch_size > 1000000)
    return fmt::format("batch_size = {}: must be in [1, 1000000]", batch_size);
  if (!(std::isfinite(lr) && lr > 0.0 && lr <= 1.0))
    return fmt::format("lr = {}: must be finite, in (0, 1]", lr);
  if (!(std::isfinite(final_lr_fraction) && final_lr_fraction > 0.0 && final_lr_fraction <= 1.0))
    return fmt::format("final_lr_fraction = {}: must be finite, in (0, 1]", final_lr_fraction);
  if (!(std::isfinite(grad_clip) && grad_clip >= 0.0))
    return fmt::format("grad_clip = {}: must be finite and >= 0", grad_clip);
  return "";
}

nlohmann::ordered_json MetaJson(const std::string& trainer, int num_demos, int epochs_done,
                                const TrainLoopOptions& loop) {
  nlohmann::ordered_json j;
  j["trainer"] = trainer;
  j["num_demos"] = num_demos;
  j["epochs_done"] = epochs_done;
  j["loop"] = {{"epochs", loop.epochs},
               {"batch_size", loop.batch_size},
               {"lr", loop.lr},
               {"final_lr_fraction", loop.final_lr_fraction},
               {"grad_clip", loop.grad_clip},
               {"seed", loop.seed}};
  return j;
}

double TrainLoopOptions::LearningRate(int epoch) const {
  if (epochs <= 1) return lr;
  const double progress = static_cast<double>(epoch - 1) / (epochs - 1);
  const double f = final_lr_fraction;
  return lr * (f + (1.0 - f) * 0.5 * (1.0 + std::cos(std::numbers::pi * progress)));
}

double EpochSummary::Loss(const std::string& name) const {
  for (const auto& [n, v] : losses)
    if (n == name) return v;
  return std::numeric_limits<double>::quiet_NaN();
}

std::string FormatEpoch(const EpochSummary& e) {
  std::string line = fmt::format("epoch {}/{}", e.epoch, e.epochs);
  for (std::size_t i = 0; i < e.losses.size(); ++i) {
    const auto& [name, value] = e.losses[i];
    if (i == 0)
      line += fmt::format("  {} {:.4f}", name, value);
    else
      line += fmt::format("{}{} {:.4f}", i == 1 ? " (" : ", ", name, value);
  }
  if (e.losses.size() > 1) line += ")";
  if (!e.details.empty()) line += "  " + e.details;
  line += fmt::format("  {:.2f} s", e.seconds);
  return line;
}

double HeadingOffset(double heading_rad, double start_heading_rad) {
  return WrapAngle(heading_rad - start_heading_rad);
}

double HeadingFromOffset(double offset_rad, double start_heading_rad) {
  return WrapAngle(offset_rad + start_heading_rad);
}

JointActionSamples SamplesFromOffsets(std::vector<double> offsets, int num_samples, int horizon,
                                      std::vector<ActionDim> robot_dims,
                                      std::vector<ActionDim> human_dims,
                                      const std::vector<double>& start_headings_rad) {
  const std::size_t D = start_headings_rad.size();
  HINDSIGHT_CHECK(D == robot_dims.size() + human_dims.size());
  HINDSIGHT_CHECK(offsets.size() == static_cast<std::size_t>(num_samples) * horizon * D);
  for (std::size_t i = 0; i < offsets.size(); ++i)
    offsets[i] = HeadingFromOffset(offsets[i], start_headings_rad[i % D]);
  JointActionSamples out;
  out.num_samples = num_samples;
  out.horizon = horizon;
  out.robot_dims = std::move(robot_dims);
  out.human_dims = std::move(human_dims);
  out.values = std::move(offsets);
  return out;
}

ConfigReader::ConfigReader(const std::string& json_text, std::string what)
    : what_(std::move(what)) {
  try {
    json_ = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    ThrowInvalid("{}: not JSON ({})", what_, e.what());
  }
  if (!json_.is_object()) ThrowInvalid("{}: must be a JSON object", what_);
}

int ConfigReader::Int(const char* key) const {
  if (!json_.contains(key) || !json_[key].is_number_integer())
    ThrowInvalid("{}: \"{}\" missing or not an integer", what_, key);
  return json_[key].get<int>();
}

double ConfigReader::Number(const char* key) const {
  if (!json_.contains(key) || !json_[key].is_number())
    ThrowInvalid("{}: \"{}\" missing or not a number", what_, key);
  return json_[key].get<double>();
}

}  // namespace hindsight::learned::planners
