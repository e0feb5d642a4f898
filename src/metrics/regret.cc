#include "metrics/regret.h"

#include <cmath>
#include <cstddef>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

void ValidateRewardsAndBeta(const char* where, std::span<const double> rewards, double beta) {
  if (rewards.empty()) ThrowInvalid("{}: expected at least one candidate reward, got none", where);
  for (std::size_t k = 0; k < rewards.size(); ++k) {
    if (!std::isfinite(rewards[k])) {
      ThrowInvalid("{}: expected finite rewards, got rewards[{}] = {}", where, k, rewards[k]);
    }
  }
  if (!std::isfinite(beta) || beta < 0.0) {
    ThrowInvalid("{}: expected a finite beta >= 0, got beta = {}", where, beta);
  }
}

// Index of the largest reward, ties to the lowest index. Precondition: non-empty.
std::size_t ArgMax(std::span<const double> rewards) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < rewards.size(); ++k) {
    if (rewards[k] > rewards[best]) best = k;
  }
  return best;
}

// P(a_k) = exp(beta (r_k - r_max)) / sum_j exp(beta (r_j - r_max)). Inputs validated.
void SoftmaxValidated(std::span<const double> rewards, double beta, double r_max,
                      std::span<double> out) {
  const std::size_t n = rewards.size();
  if (beta == 0.0) {  // uniform; also avoids 0 * (-inf) when reward gaps overflow
    for (std::size_t k = 0; k < n; ++k) out[k] = 1.0 / static_cast<double>(n);
    return;
  }
  double sum = 0.0;  // >= 1: the maximiser contributes exp(0)
  for (std::size_t k = 0; k < n; ++k) {
    out[k] = std::exp(beta * (rewards[k] - r_max));
    sum += out[k];
  }
  for (std::size_t k = 0; k < n; ++k) out[k] /= sum;
}

}  // namespace

void ChoiceProbabilities(std::span<const double> rewards, double beta, std::span<double> out) {
  ValidateRewardsAndBeta("ChoiceProbabilities", rewards, beta);
  if (out.size() != rewards.size()) {
    ThrowInvalid("ChoiceProbabilities: expected out.size() == rewards.size() = {}, got {}",
                 rewards.size(), out.size());
  }
  SoftmaxValidated(rewards, beta, rewards[ArgMax(rewards)], out);
}

RegretResult ComputeRegret(std::span<const double> rewards, int executed, double beta) {
  ValidateRewardsAndBeta("ComputeRegret", rewards, beta);
  if (executed < 0 || static_cast<std::size_t>(executed) >= rewards.size()) {
    ThrowInvalid(
        "ComputeRegret: expected 0 <= executed < {} (the number of candidates), got "
        "executed = {}",
        rewards.size(), executed);
  }
  const std::size_t best = ArgMax(rewards);
  std::vector<double> p(rewards.size());
  SoftmaxValidated(rewards, beta, rewards[best], p);

  RegretResult result;
  result.executed = executed;
  result.best = static_cast<int>(best);
  result.r_exec = rewards[static_cast<std::size_t>(executed)];
  result.r_best = rewards[best];
  result.p_exec = p[static_cast<std::size_t>(executed)];
  result.p_best = p[best];  // exp is monotone, so the reward maximiser maximises P
  result.rm = result.r_best - result.r_exec;
  result.grm = result.p_best - result.p_exec;
  return result;
}

}  // namespace hindsight
