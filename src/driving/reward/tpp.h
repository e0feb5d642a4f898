// The `tpp` reward of docs/method.md §4.2 (the cost of the tree-policy planner the
// paper used, with R = -L):
//   R = -(w_collision·collision + w_lane·lane + w_control·control) + w_progress·progress
#pragma once

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "driving/reward/reward.h"

namespace hindsight {

/// Parameters of `tpp`; each may be omitted in a log and takes this default.
struct TppParams {
  double w_collision = 10.0;
  double w_lane = 1.0;
  double w_progress = 0.3;
  double w_control = 0.05;
  double collision_sharpness = 4.0;  ///< κ of σ(-κ·d), 1/m

  /// Reads `params` over the defaults; throws InvalidInput for an unknown
  /// name or a non-finite value, or a negative collision_sharpness.
  static TppParams FromList(const std::vector<std::pair<std::string, double>>& params,
                            const std::string& source);
  /// The parameters in the order of docs/method.md §4.1, every one explicit.
  std::vector<std::pair<std::string, double>> ToList() const;
};

/// The four terms of one candidate and its reward.
struct TppTerms {
  double collision = 0.0;  ///< (1/H) Σ_j Σ_h σ(-κ·d(e_h, o_jh))
  double lane = 0.0;       ///< (1/H) Σ_h max(0, dist(p_h, ℓ) - (w_ℓ - W)/2)
  double progress = 0.0;   ///< (2/π)·atan(‖p_H - p_0‖ / d_sat)
  double control = 0.0;    ///< (1/H) Σ_h (a_h² + ψ̇_h²)
  double reward = 0.0;
};

class TppReward final : public Reward {
 public:
  explicit TppReward(const TppParams& params) : params_(params) {}
  const std::string& name() const override;
  const TppParams& params() const { return params_; }

  /// Fast evaluation: float64 throughout, but agent/step pairs whose boxes
  /// are provably so far apart that σ(-κ·d) is negligible are skipped; the
  /// skipped mass is bounded so that no reward moves by more than 1e-18 from
  /// EvaluateExact (docs/method.md §4.2 allows 1e-5 relative). The lane term
  /// by the vectorised lane kernel (driving/reward/lane_kernel.h), which gives the
  /// nearest-lane query's exact bits on every CPU.
  void Evaluate(const RewardContext& ctx, std::span<const State> candidates,
                std::span<double> rewards) const override;
  /// The collision term by the float32 SIMD kernel (driving/reward/collision_kernel.h,
  /// the build ActiveSimdIsa() names; skipped mass at most 1e-10; the other
  /// boxes' headings through the kernel's own cosine and sine), the other
  /// terms as Evaluate: within 1e-5 relative to max(1, |r|) of EvaluateExact,
  /// the same bits on every CPU.
  void EvaluateFloat32(const RewardContext& ctx, std::span<const State> candidates,
                       std::span<double> rewards) const override;
  void EvaluateExact(const RewardContext& ctx, std::span<const State> candidates,
                     std::span<double> rewards) const override;
  /// Exact terms of one candidate of H rows (for reports and tests).
  TppTerms Terms(const RewardContext& ctx, std::span<const State> candidate) const;

 private:
  void EvaluateFast(const RewardContext& ctx, std::span<const State> candidates,
                    std::span<double> rewards, bool float32) const;
  TppParams params_;
};

}  // namespace hindsight
