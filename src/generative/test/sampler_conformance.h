// The conformance suite every JointSampler passes (generative/sampler.h):
// the declared shape and dimensions, replay from a seed, concurrent calls
// with their own generators, and refused requests. A test program includes
// this header once and instantiates the suite with its own samplers:
//
//   INSTANTIATE_TEST_SUITE_P(Rules, SamplerConformanceTest,
//                            ::testing::Values(SamplerCase{...}), SamplerCaseName);
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "generative/sampler.h"

namespace hindsight::testing {

/// One sampler under test.
struct SamplerCase {
  std::string name;  ///< a test-name-safe label
  std::function<std::shared_ptr<const JointSampler>()> make;
  SamplerContext context;             ///< a context it serves
  std::vector<std::string> required;  ///< names of `context` it cannot do without
};

inline std::string SamplerCaseName(const ::testing::TestParamInfo<SamplerCase>& info) {
  return info.param.name;
}
inline void PrintTo(const SamplerCase& c, std::ostream* os) { *os << c.name; }

class SamplerConformanceTest : public ::testing::TestWithParam<SamplerCase> {
 protected:
  std::shared_ptr<const JointSampler> Make() const { return GetParam().make(); }
};

TEST_P(SamplerConformanceTest, SamplesHaveTheDeclaredShapeAndDimensions) {
  const auto sampler = Make();
  EXPECT_FALSE(sampler->name().empty());
  ASSERT_GE(sampler->horizon(), 1);
  ASSERT_FALSE(sampler->robot_dims().empty());
  for (int n : {1, 7, 64}) {
    Rng rng(5);
    const JointActionSamples s = sampler->Sample(GetParam().context, n, rng);
    EXPECT_EQ(s.Validate(), "") << n << " samples";
    EXPECT_EQ(s.num_samples, n);
    EXPECT_EQ(s.horizon, sampler->horizon());
    ASSERT_EQ(s.robot_dims.size(), sampler->robot_dims().size());
    ASSERT_EQ(s.human_dims.size(), sampler->human_dims().size());
    for (std::size_t d = 0; d < s.robot_dims.size(); ++d) {
      EXPECT_EQ(s.robot_dims[d].name, sampler->robot_dims()[d].name);
      EXPECT_EQ(s.robot_dims[d].is_angle, sampler->robot_dims()[d].is_angle);
    }
    for (std::size_t d = 0; d < s.human_dims.size(); ++d)
      EXPECT_EQ(s.human_dims[d].name, sampler->human_dims()[d].name);
  }
}

TEST_P(SamplerConformanceTest, TheSameSeedReplaysBitForBitAndAnotherSeedDiffers) {
  const auto sampler = Make(), other = Make();
  Rng a(17), b(17), c(18);
  const JointActionSamples first = sampler->Sample(GetParam().context, 32, a);
  const JointActionSamples again = other->Sample(GetParam().context, 32, b);
  const JointActionSamples elsewhere = sampler->Sample(GetParam().context, 32, c);
  EXPECT_EQ(first.values, again.values);
  EXPECT_NE(first.values, elsewhere.values);
}

TEST_P(SamplerConformanceTest, ConcurrentCallsWithTheirOwnGeneratorsAreTheSequentialOnes) {
  const auto sampler = Make();
  constexpr int kThreads = 4;
  std::vector<std::vector<double>> alone(kThreads), together(kThreads);
  for (int i = 0; i < kThreads; ++i) {
    Rng rng(100 + i);
    alone[i] = sampler->Sample(GetParam().context, 16, rng).values;
  }
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      Rng rng(100 + i);
      together[i] = sampler->Sample(GetParam().context, 16, rng).values;
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) EXPECT_EQ(alone[i], together[i]) << "thread " << i;
}

TEST_P(SamplerConformanceTest, BadRequestsAreRefused) {
  const auto sampler = Make();
  Rng rng(1);
  EXPECT_THROW(sampler->Sample(GetParam().context, 0, rng), InvalidInput);
  for (const std::string& name : GetParam().required) {
    SamplerContext without;
    for (const auto& [key, value] : GetParam().context.values)
      if (key != name) without.Set(key, value);
    EXPECT_THROW(sampler->Sample(without, 4, rng), InvalidInput) << "without " << name;
  }
  if (!GetParam().context.values.empty()) {
    SamplerContext nan = GetParam().context;
    nan.values[0].second = std::nan("");
    EXPECT_THROW(sampler->Sample(nan, 4, rng), InvalidInput);
  }
}

}  // namespace hindsight::testing
