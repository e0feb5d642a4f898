// Per-timestep Gaussian product-kernel density estimates over the joint
// (robot, human) action of a generative planner's samples ("Not All Errors Are Made
// Equal", CoRL 2024, Sec. 4.2), and the likelihoods generalized regret needs from
// them: the exact probability of a box ±δ, the Bayes conditional P(a^R | â^H) and
// the (clipped) log-density.
//
// Units: every dimension in its own (rad for a heading); robot dimensions first,
// D = D_R + D_H. Angular dimensions use the wrapped difference, in (−π, π].
// Reference (the estimate, the angle approximation and its error bound, the exact box
// and Bayes formulas, out of support, the log-density floor): docs/method.md §1,
// "The kernel density estimate and the box integrals".
#pragma once

#include <span>
#include <string>
#include <vector>

#include "generative/sampler.h"

namespace hindsight {

/// How the per-dimension bandwidths of a step's KDE are chosen.
enum class BandwidthRule {
  /// Scott's rule per dimension: h_d = max(σ_d · S^(−1/(D+4)), min_bandwidth),
  /// D the number of joint dimensions of the KDE (D_R + D_H), σ_d the sample
  /// standard deviation of dimension d at that step (S − 1 denominator, as
  /// scipy.stats.gaussian_kde; for an angular dimension the deviations are the
  /// wrapped differences from the circular mean). This is the diagonal of
  /// scipy's Scott bandwidth matrix: a product kernel, no correlations.
  kScott,
  /// h_d = KdeOptions::fixed_bandwidths[d] at every step.
  kFixed,
};

/// Options of a step's KDE.
struct KdeOptions {
  BandwidthRule bandwidth_rule = BandwidthRule::kScott;
  /// [D] bandwidths in the units of each joint dimension (robot dims first),
  /// each finite and > 0; required (and only allowed) with kFixed.
  std::vector<double> fixed_bandwidths;
  /// Floor of Scott's bandwidths, in every dimension's units, finite and > 0.
  /// It matters only for (near-)constant dimensions: σ_d = 0 (all samples
  /// equal, or S = 1) gives h_d = min_bandwidth, so the kernel is a near-delta
  /// and a box ±δ around a query holds the sample iff it lies within δ.
  double min_bandwidth = 1e-6;
  /// Empty when valid, else a message naming the field and its value, e.g.
  /// "fixed_bandwidths[1] = -0.2: must be finite and > 0". The size of
  /// fixed_bandwidths against D is checked by StepKde.
  std::string Validate() const;
};

/// KdeOptions from a bandwidth spec as a user types it: "scott" (Scott's rule
/// per step, the default) or one fixed bandwidth h (a finite number > 0 in
/// the joint dimensions' units) used for all `dims` dimensions. Throws
/// InvalidInput "<text>: must be scott or a fixed bandwidth (a finite number
/// > 0)" otherwise; `dims` must be >= 1.
KdeOptions ParseBandwidthSpec(const std::string& text, int dims);

/// Trajectron++'s lower bound on a KDE log-density, nats.
inline constexpr double kDefaultLogDensityFloor = -20.0;

/// Scott's bandwidths [D] of step `step` (see BandwidthRule::kScott). Throws
/// InvalidInput when `samples` is invalid, `step` is not in [0, T), or
/// min_bandwidth is not finite and > 0.
std::vector<double> ScottBandwidths(const JointActionSamples& samples, int step,
                                    double min_bandwidth);

/// P(a < Z < b) for a standard normal Z and a <= b, from std::erfc on the tail
/// side so that the result keeps its relative precision far in the tails.
double StandardNormalInterval(double a, double b);

class HumanConditional;

/// The product-kernel KDE of one step of a batch of joint samples. Copies the
/// step's [S, D] values; immutable, cheap to query from several threads.
class StepKde {
 public:
  /// The KDE of step `step` of `samples`. Throws InvalidInput when `samples`
  /// is invalid, `step` is not in [0, T), `options` fails Validate, or
  /// fixed_bandwidths does not have D values.
  StepKde(const JointActionSamples& samples, int step, const KdeOptions& options = {});

  int step() const { return step_; }
  int num_samples() const { return num_samples_; }
  int dims() const { return static_cast<int>(is_angle_.size()); }
  int num_robot_dims() const { return num_robot_dims_; }
  int num_human_dims() const { return dims() - num_robot_dims_; }
  /// h_d, [D], in each dimension's units (robot dims first).
  const std::vector<double>& bandwidths() const { return bandwidths_; }

  /// p_t(q), density in the product of the dimensions' inverse units; `query`
  /// is [D] joint values. Underflows to 0 far from every sample (use
  /// LogDensity there). Throws InvalidInput when `query` is not [D] or not finite.
  double Density(std::span<const double> query) const;
  /// log p_t(q) by log-sum-exp, exact and finite for any finite query, nats.
  double LogDensity(std::span<const double> query) const;
  /// max(log p_t(q), floor_nats) (Trajectron++ style).
  double ClippedLogDensity(std::span<const double> query,
                           double floor_nats = kDefaultLogDensityFloor) const;
  /// P(a ∈ B(q, δ)), exact (see the file comment); `query` and `half_widths`
  /// are [D], half widths finite and > 0 in each dimension's units. In [0, 1].
  /// Throws InvalidInput on a wrong size or a bad value.
  double BoxProbability(std::span<const double> query, std::span<const double> half_widths) const;

  /// Conditions the KDE on the observed human action at this step: `human_query`
  /// and `human_half_widths` are [D_H] (empty when D_H = 0: then the
  /// conditional is the robot marginal). The result serves any number of robot
  /// queries in O(S · D_R) each. It refers to this StepKde, which must outlive
  /// it. Throws InvalidInput on a wrong size or a bad value.
  HumanConditional ConditionOnHuman(std::span<const double> human_query,
                                    std::span<const double> human_half_widths) const&;
  /// Not on a temporary StepKde: the result would dangle.
  HumanConditional ConditionOnHuman(std::span<const double>,
                                    std::span<const double>) const&& = delete;

 private:
  friend class HumanConditional;
  // The box factor Π_{d in [d0, d1)} of sample s; the log kernel likewise.
  double BoxFactor(int s, int d0, int d1, std::span<const double> query,
                   std::span<const double> half_widths) const;
  double LogKernel(int s, int d0, int d1, std::span<const double> query) const;
  void CheckQuery(std::string_view what, int d0, int d1, std::span<const double> query) const;
  void CheckHalfWidths(std::string_view what, int d0, int d1,
                       std::span<const double> half_widths) const;

  int step_ = 0;
  int num_samples_ = 0;
  int num_robot_dims_ = 0;
  std::vector<bool> is_angle_;      // [D]
  std::vector<std::string> names_;  // [D]
  std::vector<double> bandwidths_;  // [D]
  std::vector<double> log_norm_;    // [D]: −log h_d − ½ log 2π
  std::vector<double> x_;           // [S, D] the step's samples
};

/// The KDE of one step conditioned on an observed human action â^H (the
/// Bayes formula of the file comment). Obtain from StepKde::ConditionOnHuman.
class HumanConditional {
 public:
  /// P(B(â^H)) = (1/S) Σ_s g_s(â^H), the Bayes denominator; 1 when D_H = 0.
  double human_box_probability() const { return human_box_probability_; }
  /// log p(â^H), the human marginal log-density (nats); 0 when D_H = 0.
  double human_log_density() const { return human_log_density_; }
  /// True when the observed human action lies outside the planner's support:
  /// P(B(â^H)) <= min_human_box_probability (>= 0). With 0 it flags exactly
  /// the underflow of the denominator, where RobotBoxProbability is defined as
  /// 0. A positive threshold also flags actions the samples barely reach
  /// (1e-12 ≈ seven bandwidths from every sample in one dimension), whose
  /// conditionals rest on kernel tails.
  bool OutOfSupport(double min_human_box_probability) const {
    return human_box_probability_ <= min_human_box_probability;
  }

  /// P(a^R ∈ B(a^R, δ^R) | â^H ∈ B(â^H, δ^H)) = Σ_s r_s g_s / Σ_s g_s, in
  /// [0, 1]; 0 when the denominator underflowed to 0. `robot_query` and
  /// `robot_half_widths` are [D_R]. Throws InvalidInput on a wrong size or a
  /// bad value.
  double RobotBoxProbability(std::span<const double> robot_query,
                             std::span<const double> robot_half_widths) const;
  /// log p(a^R | â^H) = log p(a^R, â^H) − log p(â^H), nats, exact (log-sum-exp),
  /// unclipped; `robot_query` is [D_R].
  double RobotLogDensity(std::span<const double> robot_query) const;

 private:
  friend class StepKde;
  explicit HumanConditional(const StepKde* kde) : kde_(kde) {}
  const StepKde* kde_;
  std::vector<double> box_weights_;  // [S]: g_s(â^H)
  std::vector<double> log_weights_;  // [S]: log kernel of the human block
  double box_weight_sum_ = 0.0;      // Σ_s g_s
  double log_weight_lse_ = 0.0;      // log Σ_s exp(log_weights_)
  double human_box_probability_ = 1.0;
  double human_log_density_ = 0.0;
};

}  // namespace hindsight
