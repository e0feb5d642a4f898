#include "generative/generalized_regret.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "metrics/aggregate.h"

namespace hindsight {

std::string GeneralizedRegretOptions::Validate() const {
  if (auto e = kde.Validate(); !e.empty()) return "kde." + e;
  if (likelihood != RegretLikelihood::kBoxProbability &&
      likelihood != RegretLikelihood::kLogDensity) {
    return fmt::format("likelihood = {}: not a RegretLikelihood", static_cast<int>(likelihood));
  }
  if (!(std::isfinite(box_half_width) && box_half_width > 0.0)) {
    return fmt::format("box_half_width = {}: must be finite and > 0", box_half_width);
  }
  for (size_t d = 0; d < box_half_widths.size(); ++d) {
    if (!(std::isfinite(box_half_widths[d]) && box_half_widths[d] > 0.0)) {
      return fmt::format("box_half_widths[{}] = {}: must be finite and > 0", d, box_half_widths[d]);
    }
  }
  if (!std::isfinite(log_density_floor)) {
    return fmt::format("log_density_floor = {}: must be finite", log_density_floor);
  }
  if (!(std::isfinite(min_support_probability) && min_support_probability >= 0.0)) {
    return fmt::format("min_support_probability = {}: must be finite and >= 0",
                       min_support_probability);
  }
  return "";
}

GeneralizedRegretResult ComputeGeneralizedRegret(const JointActionSamples& samples,
                                                 const std::vector<ActionTrajectory>& candidates,
                                                 const ActionTrajectory& executed_robot,
                                                 const ActionTrajectory& observed_human,
                                                 const GeneralizedRegretOptions& options) {
  constexpr std::string_view kWho = "ComputeGeneralizedRegret";
  if (auto e = options.Validate(); !e.empty()) {
    ThrowInvalid("{}: GeneralizedRegretOptions.{}", kWho, e);
  }
  if (auto e = samples.Validate(); !e.empty()) ThrowInvalid("{}: samples.{}", kWho, e);
  const int horizon = samples.horizon;
  const int dims = samples.dims();
  const int dr = samples.num_robot_dims();
  const int dh = samples.num_human_dims();
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (auto e = candidates[k].Validate(fmt::format("candidates[{}]", k), horizon, dr);
        !e.empty()) {
      ThrowInvalid("{}: {}", kWho, e);
    }
  }
  if (auto e = executed_robot.Validate("executed_robot", horizon, dr); !e.empty()) {
    ThrowInvalid("{}: {}", kWho, e);
  }
  if (auto e = observed_human.Validate("observed_human", horizon, dh); !e.empty()) {
    ThrowInvalid("{}: {}", kWho, e);
  }
  std::vector<double> half_widths = options.box_half_widths;
  if (half_widths.empty()) {
    half_widths.assign(dims, options.box_half_width);
  } else if (static_cast<int>(half_widths.size()) != dims) {
    ThrowInvalid(
        "{}: GeneralizedRegretOptions.box_half_widths has {} values: expected one per joint "
        "dimension, D = {} (D_R = {} + D_H = {})",
        kWho, half_widths.size(), dims, dr, dh);
  }
  const std::span<const double> robot_half(half_widths.data(), dr);
  const std::span<const double> human_half(half_widths.data() + dr, dh);

  const int m = static_cast<int>(candidates.size());
  const bool box = options.likelihood == RegretLikelihood::kBoxProbability;
  GeneralizedRegretResult result;
  result.num_candidates = m;
  result.steps.resize(horizon);
  result.candidate_likelihoods.resize(static_cast<size_t>(horizon) * m);
  result.bandwidths.reserve(static_cast<size_t>(horizon) * dims);
  std::vector<double> in_support(horizon);
  for (int t = 0; t < horizon; ++t) {
    const StepKde kde(samples, t, options.kde);
    result.bandwidths.insert(result.bandwidths.end(), kde.bandwidths().begin(),
                             kde.bandwidths().end());
    const HumanConditional cond = kde.ConditionOnHuman(observed_human.step(t), human_half);
    auto likelihood = [&](std::span<const double> robot_action) {
      return box ? cond.RobotBoxProbability(robot_action, robot_half)
                 : std::max(cond.RobotLogDensity(robot_action), options.log_density_floor);
    };
    GeneralizedRegretStep& step = result.steps[t];
    step.exec_likelihood = likelihood(executed_robot.step(t));
    step.best_likelihood = step.exec_likelihood;
    step.best = kExecutedIsBest;
    for (int k = 0; k < m; ++k) {
      const double p = likelihood(candidates[k].step(t));
      result.candidate_likelihoods[static_cast<size_t>(t) * m + k] = p;
      if (p > step.best_likelihood) {
        step.best_likelihood = p;
        step.best = k;
      }
    }
    step.grm = step.best_likelihood - step.exec_likelihood;
    step.human_box_probability = cond.human_box_probability();
    step.human_log_density = cond.human_log_density();
    step.out_of_support = cond.OutOfSupport(options.min_support_probability);
    result.num_out_of_support += step.out_of_support ? 1 : 0;
    in_support[t] = step.out_of_support ? std::numeric_limits<double>::quiet_NaN() : step.grm;
  }
  std::vector<double> grm(horizon);
  for (int t = 0; t < horizon; ++t) grm[t] = result.steps[t].grm;
  const StepAggregate all = AggregateSteps(grm);
  result.avg = all.avg;
  result.wst = all.wst;
  result.avg_in_support = AggregateSteps(in_support).avg;
  return result;
}

}  // namespace hindsight
