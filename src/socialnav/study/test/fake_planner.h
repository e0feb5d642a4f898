// A fake social-navigation planner for the socialnav/study tests: it returns fixed
// joint samples (robot and human heading per step, cycled to the requested
// count), so executed-plan choices and predictions can be worked out by hand.
// It draws one uniform per sample from the Rng and adds `jitter` times it to
// every value (0 by default: fixed samples), so replay from a seed matters.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "generative/sampler.h"
#include "socialnav/study/planner.h"

namespace hindsight::socialnav::study::testing {

class FakePlanner : public JointSampler {
 public:
  /// `robot[s]` and `human[s]`: T headings of sample s (all of the same size).
  FakePlanner(std::vector<std::vector<double>> robot, std::vector<std::vector<double>> human,
              double jitter = 0.0, std::string robot_dim = kRobotHeadingDim)
      : robot_(std::move(robot)),
        human_(std::move(human)),
        jitter_(jitter),
        robot_dim_(std::move(robot_dim)) {}

  std::string name() const override { return "fake"; }
  int horizon() const override { return static_cast<int>(robot_[0].size()); }
  std::vector<ActionDim> robot_dims() const override { return {{robot_dim_, true}}; }
  std::vector<ActionDim> human_dims() const override { return {{kHumanHeadingDim, true}}; }

 protected:
  JointActionSamples DoSample(const SamplerContext&, int num_samples, Rng& rng) const override {
    JointActionSamples out;
    out.num_samples = num_samples;
    out.horizon = horizon();
    out.robot_dims = robot_dims();
    out.human_dims = human_dims();
    for (int s = 0; s < num_samples; ++s) {
      const std::size_t i = static_cast<std::size_t>(s) % robot_.size();
      const double shift = jitter_ * rng.Uniform();
      for (int t = 0; t < horizon(); ++t) {
        out.values.push_back(robot_[i][t] + shift);
        out.values.push_back(human_[i][t] + shift);
      }
    }
    return out;
  }

 private:
  std::vector<std::vector<double>> robot_, human_;
  double jitter_;
  std::string robot_dim_;
};

/// `value` repeated over the world's T steps.
inline std::vector<double> Constant(double value) {
  return std::vector<double>(static_cast<std::size_t>(StudyWorld().num_steps()), value);
}

}  // namespace hindsight::socialnav::study::testing
