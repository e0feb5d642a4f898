#include "driving/example/example_dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "driving/scoring/scorer.h"

namespace hindsight {
namespace {

TEST(ExampleOptionsTest, DefaultsAreValid) { EXPECT_EQ(ExampleOptions{}.Validate(), ""); }

TEST(ExampleOptionsTest, BadOptionsNameTheField) {
  ExampleOptions o;
  o.candidates = 0;
  EXPECT_THAT(o.Validate(), ::testing::HasSubstr("candidates = 0"));
  EXPECT_THROW(MakeExampleScene(o, 0), InvalidInput);
}

TEST(ExampleDatasetTest, ReplaysBitForBitFromItsSeed) {
  const ExampleOptions o;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(MakeExampleScene(o, i) == MakeExampleScene(o, i)) << i;
  ExampleOptions other = o;
  other.seed = 99;
  EXPECT_FALSE(MakeExampleScene(o, 1) == MakeExampleScene(other, 1));
}

TEST(ExampleDatasetTest, ScenesAreValidLogs) {
  ExampleOptions o;
  o.candidates = 9;
  for (int i = 0; i < 4; ++i) {
    const Deployment d = MakeExampleScene(o, i);
    EXPECT_NO_THROW(ValidateDeployment(d, "example"));
    EXPECT_EQ(d.scene, ExampleSceneId(i));
    EXPECT_EQ(d.replans.size(), 21u);  // 10 s at 0.5 s, the last horizon past the end
  }
}

// End to end: the example store scores to a regret distribution that is not
// degenerate, and the default float32 reward agrees with the float64
// reference (docs/method.md §4.2: 1e-5 relative to max(1, |score|)) on every
// scene and step score, the argmax of each replan included.
TEST(ExampleDatasetTest, ScoresNonDegenerateAndFastMatchesExact) {
  const ExampleOptions o;
  ScoreOptions fast, exact;
  fast.keep_steps = exact.keep_steps = true;
  ASSERT_EQ(fast.precision, RewardPrecision::kFloat32);
  exact.precision = RewardPrecision::kReference;
  double max_grm = 0, min_grm = 1;
  for (int i = 0; i < o.scenes; ++i) {
    const Deployment d = MakeExampleScene(o, i);
    const SceneScores a = ScoreDeployment(d, fast);
    const SceneScores b = ScoreDeployment(d, exact);
    ASSERT_EQ(a.values.size(), b.values.size());
    for (std::size_t c = 0; c < a.values.size(); ++c) {
      if (std::isnan(b.values[c])) {
        EXPECT_TRUE(std::isnan(a.values[c]));
        continue;
      }
      EXPECT_LE(std::abs(a.values[c] - b.values[c]), 1e-5 * std::max(1.0, std::abs(b.values[c])));
    }
    for (std::size_t c = 0; c < a.step_values.size(); ++c) {
      if (std::isnan(b.step_values[c])) continue;
      EXPECT_LE(std::abs(a.step_values[c] - b.step_values[c]),
                1e-5 * std::max(1.0, std::abs(b.step_values[c])));
    }
    max_grm = std::max(max_grm, a.values[2]);  // grm_wst
    min_grm = std::min(min_grm, a.values[2]);
  }
  EXPECT_GT(max_grm, 0.05);           // some scene has a clearly regretted step
  EXPECT_LT(min_grm, 0.2 * max_grm);  // and not every scene does
}

}  // namespace
}  // namespace hindsight
