#include "generative/kde.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/error.h"
#include "core/types.h"

namespace hindsight {

namespace {

constexpr double kInvSqrt2 = 0.70710678118654752440;
const double kHalfLog2Pi = 0.5 * std::log(2.0 * std::numbers::pi);

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

// log Σ_i exp(v_i) of a non-empty list of finite values.
double LogSumExp(std::span<const double> v) {
  HINDSIGHT_CHECK(!v.empty());
  const double m = *std::max_element(v.begin(), v.end());
  double sum = 0.0;
  for (const double x : v) sum += std::exp(x - m);
  return m + std::log(sum);
}

void CheckSamplesAndStep(const JointActionSamples& samples, int step, std::string_view who) {
  if (const std::string e = samples.Validate(); !e.empty()) {
    ThrowInvalid("{}: JointActionSamples.{}", who, e);
  }
  if (step < 0 || step >= samples.horizon) {
    ThrowInvalid("{}: step = {}: must be in [0, horizon = {})", who, step, samples.horizon);
  }
}

}  // namespace

KdeOptions ParseBandwidthSpec(const std::string& text, int dims) {
  if (dims < 1) ThrowInvalid("ParseBandwidthSpec: dims = {}: must be >= 1", dims);
  KdeOptions kde;
  if (text == "scott") return kde;
  std::size_t used = 0;
  double h = std::numeric_limits<double>::quiet_NaN();
  try {
    h = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(h) || !(h > 0.0))
    ThrowInvalid("{}: must be scott or a fixed bandwidth (a finite number > 0)", text);
  kde.bandwidth_rule = BandwidthRule::kFixed;
  kde.fixed_bandwidths.assign(static_cast<std::size_t>(dims), h);
  return kde;
}

std::string KdeOptions::Validate() const {
  if (!PositiveFinite(min_bandwidth)) {
    return fmt::format("min_bandwidth = {}: must be finite and > 0", min_bandwidth);
  }
  switch (bandwidth_rule) {
    case BandwidthRule::kScott:
      if (!fixed_bandwidths.empty()) {
        return fmt::format(
            "fixed_bandwidths has {} values but bandwidth_rule = scott: set bandwidth_rule = "
            "fixed to use them",
            fixed_bandwidths.size());
      }
      break;
    case BandwidthRule::kFixed:
      if (fixed_bandwidths.empty()) {
        return "fixed_bandwidths is empty: bandwidth_rule = fixed needs one per joint dimension";
      }
      for (size_t d = 0; d < fixed_bandwidths.size(); ++d) {
        if (!PositiveFinite(fixed_bandwidths[d])) {
          return fmt::format("fixed_bandwidths[{}] = {}: must be finite and > 0", d,
                             fixed_bandwidths[d]);
        }
      }
      break;
    default:
      return fmt::format("bandwidth_rule = {}: not a BandwidthRule",
                         static_cast<int>(bandwidth_rule));
  }
  return "";
}

double StandardNormalInterval(double a, double b) {
  HINDSIGHT_CHECK(a <= b);
  // Φ(x) = ½ erfc(−x/√2); take the difference of the two small tails.
  if (a >= 0.0) return 0.5 * (std::erfc(a * kInvSqrt2) - std::erfc(b * kInvSqrt2));
  if (b <= 0.0) return 0.5 * (std::erfc(-b * kInvSqrt2) - std::erfc(-a * kInvSqrt2));
  return 1.0 - 0.5 * (std::erfc(-a * kInvSqrt2) + std::erfc(b * kInvSqrt2));
}

std::vector<double> ScottBandwidths(const JointActionSamples& samples, int step,
                                    double min_bandwidth) {
  CheckSamplesAndStep(samples, step, "ScottBandwidths");
  if (!PositiveFinite(min_bandwidth)) {
    ThrowInvalid("ScottBandwidths: min_bandwidth = {}: must be finite and > 0", min_bandwidth);
  }
  const int n = samples.num_samples;
  const int dims = samples.dims();
  const double factor = std::pow(static_cast<double>(n), -1.0 / (dims + 4.0));
  std::vector<double> h(dims, min_bandwidth);
  if (n < 2) return h;  // σ undefined (S − 1 = 0): the floor
  for (int d = 0; d < dims; ++d) {
    double centre = 0.0;
    if (samples.dim(d).is_angle) {
      double sum_sin = 0.0, sum_cos = 0.0;
      for (int s = 0; s < n; ++s) {
        sum_sin += std::sin(samples.at(s, step, d));
        sum_cos += std::cos(samples.at(s, step, d));
      }
      centre = std::atan2(sum_sin, sum_cos);
    } else {
      for (int s = 0; s < n; ++s) centre += samples.at(s, step, d);
      centre /= n;
    }
    double sum_sq = 0.0;
    for (int s = 0; s < n; ++s) {
      double u = samples.at(s, step, d) - centre;
      if (samples.dim(d).is_angle) u = WrapAngle(u);
      sum_sq += u * u;
    }
    const double sigma = std::sqrt(sum_sq / (n - 1));
    h[d] = std::max(sigma * factor, min_bandwidth);
  }
  return h;
}

StepKde::StepKde(const JointActionSamples& samples, int step, const KdeOptions& options) {
  CheckSamplesAndStep(samples, step, "StepKde");
  if (const std::string e = options.Validate(); !e.empty()) ThrowInvalid("KdeOptions.{}", e);
  step_ = step;
  num_samples_ = samples.num_samples;
  num_robot_dims_ = samples.num_robot_dims();
  const int dims = samples.dims();
  if (options.bandwidth_rule == BandwidthRule::kFixed) {
    if (static_cast<int>(options.fixed_bandwidths.size()) != dims) {
      ThrowInvalid(
          "KdeOptions.fixed_bandwidths has {} values: expected one per joint dimension, D = {} "
          "(D_R = {} + D_H = {})",
          options.fixed_bandwidths.size(), dims, samples.num_robot_dims(),
          samples.num_human_dims());
    }
    bandwidths_ = options.fixed_bandwidths;
  } else {
    bandwidths_ = ScottBandwidths(samples, step, options.min_bandwidth);
  }
  is_angle_.resize(dims);
  names_.resize(dims);
  log_norm_.resize(dims);
  for (int d = 0; d < dims; ++d) {
    is_angle_[d] = samples.dim(d).is_angle;
    names_[d] = samples.dim(d).name;
    log_norm_[d] = -std::log(bandwidths_[d]) - kHalfLog2Pi;
  }
  x_.reserve(static_cast<size_t>(num_samples_) * dims);
  for (int s = 0; s < num_samples_; ++s) {
    const auto r = samples.row(s, step);
    x_.insert(x_.end(), r.begin(), r.end());
  }
}

void StepKde::CheckQuery(std::string_view what, int d0, int d1,
                         std::span<const double> query) const {
  if (static_cast<int>(query.size()) != d1 - d0) {
    ThrowInvalid("StepKde (step {}): {}.size() = {}: expected {}", step_, what, query.size(),
                 d1 - d0);
  }
  for (int d = d0; d < d1; ++d) {
    if (!std::isfinite(query[d - d0])) {
      ThrowInvalid("StepKde (step {}): {}[{}] '{}' = {}: must be finite", step_, what, d - d0,
                   names_[d], query[d - d0]);
    }
  }
}

void StepKde::CheckHalfWidths(std::string_view what, int d0, int d1,
                              std::span<const double> half_widths) const {
  if (static_cast<int>(half_widths.size()) != d1 - d0) {
    ThrowInvalid("StepKde (step {}): {}.size() = {}: expected {}", step_, what, half_widths.size(),
                 d1 - d0);
  }
  for (int d = d0; d < d1; ++d) {
    if (!PositiveFinite(half_widths[d - d0])) {
      ThrowInvalid("StepKde (step {}): {}[{}] '{}' = {}: must be finite and > 0", step_, what,
                   d - d0, names_[d], half_widths[d - d0]);
    }
  }
}

double StepKde::BoxFactor(int s, int d0, int d1, std::span<const double> query,
                          std::span<const double> half_widths) const {
  const double* x = &x_[static_cast<size_t>(s) * dims()];
  double f = 1.0;
  for (int d = d0; d < d1 && f > 0.0; ++d) {
    double u = query[d - d0] - x[d];
    if (is_angle_[d]) u = WrapAngle(u);
    const double inv_h = 1.0 / bandwidths_[d];
    const double dd = half_widths[d - d0];
    f *= StandardNormalInterval((u - dd) * inv_h, (u + dd) * inv_h);
  }
  return f;
}

double StepKde::LogKernel(int s, int d0, int d1, std::span<const double> query) const {
  const double* x = &x_[static_cast<size_t>(s) * dims()];
  double l = 0.0;
  for (int d = d0; d < d1; ++d) {
    double u = query[d - d0] - x[d];
    if (is_angle_[d]) u = WrapAngle(u);
    const double z = u / bandwidths_[d];
    l += log_norm_[d] - 0.5 * z * z;
  }
  return l;
}

double StepKde::LogDensity(std::span<const double> query) const {
  CheckQuery("query", 0, dims(), query);
  std::vector<double> l(num_samples_);
  for (int s = 0; s < num_samples_; ++s) l[s] = LogKernel(s, 0, dims(), query);
  return LogSumExp(l) - std::log(static_cast<double>(num_samples_));
}

double StepKde::Density(std::span<const double> query) const { return std::exp(LogDensity(query)); }

double StepKde::ClippedLogDensity(std::span<const double> query, double floor_nats) const {
  if (std::isnan(floor_nats)) ThrowInvalid("StepKde: log-density floor_nats is NaN");
  return std::max(LogDensity(query), floor_nats);
}

double StepKde::BoxProbability(std::span<const double> query,
                               std::span<const double> half_widths) const {
  CheckQuery("query", 0, dims(), query);
  CheckHalfWidths("half_widths", 0, dims(), half_widths);
  double sum = 0.0;
  for (int s = 0; s < num_samples_; ++s) sum += BoxFactor(s, 0, dims(), query, half_widths);
  return std::min(1.0, sum / num_samples_);
}

HumanConditional StepKde::ConditionOnHuman(std::span<const double> human_query,
                                           std::span<const double> human_half_widths) const& {
  const int dr = num_robot_dims_;
  CheckQuery("human_query", dr, dims(), human_query);
  CheckHalfWidths("human_half_widths", dr, dims(), human_half_widths);
  HumanConditional c(this);
  c.box_weights_.resize(num_samples_);
  c.log_weights_.resize(num_samples_);
  c.box_weight_sum_ = 0.0;
  for (int s = 0; s < num_samples_; ++s) {
    c.box_weights_[s] = BoxFactor(s, dr, dims(), human_query, human_half_widths);
    c.log_weights_[s] = LogKernel(s, dr, dims(), human_query);
    c.box_weight_sum_ += c.box_weights_[s];
  }
  c.log_weight_lse_ = LogSumExp(c.log_weights_);
  const double log_s = std::log(static_cast<double>(num_samples_));
  c.human_box_probability_ = std::min(1.0, c.box_weight_sum_ / num_samples_);
  c.human_log_density_ = c.log_weight_lse_ - log_s;
  return c;
}

double HumanConditional::RobotBoxProbability(std::span<const double> robot_query,
                                             std::span<const double> robot_half_widths) const {
  const int dr = kde_->num_robot_dims_;
  kde_->CheckQuery("robot_query", 0, dr, robot_query);
  kde_->CheckHalfWidths("robot_half_widths", 0, dr, robot_half_widths);
  if (box_weight_sum_ == 0.0) return 0.0;  // outside the support: defined as 0, flagged
  double num = 0.0;
  for (int s = 0; s < kde_->num_samples_; ++s) {
    if (box_weights_[s] == 0.0) continue;
    num += box_weights_[s] * kde_->BoxFactor(s, 0, dr, robot_query, robot_half_widths);
  }
  // Each term is <= its weight, so num <= the sum; the min guards the rounding.
  return std::min(1.0, num / box_weight_sum_);
}

double HumanConditional::RobotLogDensity(std::span<const double> robot_query) const {
  const int dr = kde_->num_robot_dims_;
  kde_->CheckQuery("robot_query", 0, dr, robot_query);
  std::vector<double> l(kde_->num_samples_);
  for (int s = 0; s < kde_->num_samples_; ++s) {
    l[s] = log_weights_[s] + kde_->LogKernel(s, 0, dr, robot_query);
  }
  return LogSumExp(l) - log_weight_lse_;
}

}  // namespace hindsight
