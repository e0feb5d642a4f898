#include "casestudy/summary.h"

#include <gtest/gtest.h>

#include <cmath>

#include "casestudy/protocol.h"
#include "core/error.h"

namespace hindsight::casestudy {
namespace {

SceneRow Row(const std::string& model, const std::string& method, int seed,
             const std::string& group, const std::string& scene, int replicate, double cost,
             int frames, double grm) {
  SceneRow r;
  r.model = model;
  r.method = method;
  r.family = method == kBase ? "base" : "main";
  r.seed = seed;
  r.group = group;
  r.scene = scene;
  r.replicate = replicate;
  r.collision_cost = cost;
  r.frames_in_collision = frames;
  r.grm_mean = grm;
  return r;
}

// Two held-out high scenes (A, B) and one low (C), two replicates each.
std::vector<SceneRow> Rows() {
  return {
      // base: A costs 2 and 4 (4 frames each), B none; GRM A .2/.4, B .1/.1
      Row("base", kBase, 0, "high", "A", 0, 2, 4, 0.2),
      Row("base", kBase, 0, "high", "A", 1, 4, 4, 0.4),
      Row("base", kBase, 0, "high", "B", 0, 0, 0, 0.1),
      Row("base", kBase, 0, "high", "B", 1, 0, 0, 0.1),
      Row("base", kBase, 0, "low", "C", 0, 0, 0, 0.0),
      Row("base", kBase, 0, "low", "C", 1, 0, 0, 0.0),
      // High-FT seed 1: A 1 and 1 (2 frames each), B none
      Row("high-s1", kHigh, 1, "high", "A", 0, 1, 2, 0.1),
      Row("high-s1", kHigh, 1, "high", "A", 1, 1, 2, 0.1),
      Row("high-s1", kHigh, 1, "high", "B", 0, 0, 0, 0.0),
      Row("high-s1", kHigh, 1, "high", "B", 1, 0, 0, 0.0),
      Row("high-s1", kHigh, 1, "low", "C", 0, 0, 0, 0.0),
      Row("high-s1", kHigh, 1, "low", "C", 1, 0, 0, 0.0),
      // High-FT seed 2: A 2 and 2 (4 frames each), B 1 and 1 (2 frames each)
      Row("high-s2", kHigh, 2, "high", "A", 0, 2, 4, 0.2),
      Row("high-s2", kHigh, 2, "high", "A", 1, 2, 4, 0.2),
      Row("high-s2", kHigh, 2, "high", "B", 0, 1, 2, 0.1),
      Row("high-s2", kHigh, 2, "high", "B", 1, 1, 2, 0.1),
      Row("high-s2", kHigh, 2, "low", "C", 0, 0, 0, 0.0),
      Row("high-s2", kHigh, 2, "low", "C", 1, 0, 0, 0.0),
  };
}

TEST(SummaryTest, ModelMeasuresMatchHandComputedValues) {
  const ModelMeasures base = MeasureModel(Rows(), "base", "high");
  EXPECT_DOUBLE_EQ(base.collision_cost, 1.5);    // mean(mean(2, 4), 0)
  EXPECT_DOUBLE_EQ(base.severity_pooled, 0.75);  // (2 + 4) / (4 + 4)
  EXPECT_DOUBLE_EQ(base.severity_scene, 0.75);   // only A had contact: 6 / 8
  EXPECT_DOUBLE_EQ(base.regret, 0.2);            // mean(0.3, 0.1)
  EXPECT_EQ(base.scenes, 2);
  const ModelMeasures s2 = MeasureModel(Rows(), "high-s2", "high");
  EXPECT_DOUBLE_EQ(s2.collision_cost, 1.5);        // mean(2, 1)
  EXPECT_DOUBLE_EQ(s2.severity_pooled, 6.0 / 12);  // (4 + 2) / (8 + 4)
  EXPECT_DOUBLE_EQ(s2.severity_scene, 0.5);        // mean(4/8, 2/4)
  const ModelMeasures low = MeasureModel(Rows(), "base", "low");
  EXPECT_TRUE(std::isnan(low.severity_pooled));  // no contact at all
  EXPECT_THROW(MeasureModel(Rows(), "nosuch", "high"), InvalidInput);
}

TEST(SummaryTest, SceneValuesAverageReplicatesThenSeeds) {
  const SceneValues v = MethodSceneValues(Rows(), kHigh, "high", "collision_cost");
  ASSERT_EQ(v.scenes, (std::vector<std::string>{"A", "B"}));
  EXPECT_DOUBLE_EQ(v.values[0], 1.5);  // mean(1, 2)
  EXPECT_DOUBLE_EQ(v.values[1], 0.5);  // mean(0, 1)
  const SceneValues g = MethodSceneValues(Rows(), kHigh, "high", "regret");
  EXPECT_DOUBLE_EQ(g.values[0], 0.15);
}

TEST(SummaryTest, Table2IsMeanAndStdOverSeedsWithChangeAgainstBase) {
  const Tables t = Summarize(Rows(), {}, SummaryOptions{});
  const FlatRow* high = nullptr;
  for (const FlatRow& r : t.table2)
    if (Find(r, "group")->text == "high" && Find(r, "method")->text == kHigh) high = &r;
  ASSERT_NE(high, nullptr);
  EXPECT_DOUBLE_EQ(Find(*high, "collision_cost_mean")->number, 1.0);              // mean(0.5, 1.5)
  EXPECT_NEAR(Find(*high, "collision_cost_std")->number, std::sqrt(0.5), 1e-12);  // ddof 1
  EXPECT_NEAR(Find(*high, "collision_cost_change_pct")->number, -100.0 / 3, 1e-9);
  EXPECT_DOUBLE_EQ(Find(*high, "seeds")->number, 2);
  EXPECT_DOUBLE_EQ(Find(*high, "paper_collision_cost")->number, 3.763);
  // The contrast High - Base on high scenes: per scene (1.5 - 3, 0.5 - 0).
  bool found = false;
  for (const FlatRow& r : t.contrasts) {
    if (Find(r, "group")->text == "high" && Find(r, "measure")->text == "collision_cost" &&
        Find(r, "a")->text == kHigh && Find(r, "b")->text == kBase) {
      found = true;
      EXPECT_DOUBLE_EQ(Find(r, "estimate")->number, -0.5);
      EXPECT_FALSE(Find(r, "testable")->flag);  // 2 scenes: 3 resample outcomes
    }
  }
  EXPECT_TRUE(found);
}

TEST(SummaryTest, TablesHoldThePapersNumbers) {
  EXPECT_DOUBLE_EQ(PaperTable2("high", kBase).collision_cost, 10.829);
  EXPECT_DOUBLE_EQ(PaperTable2("low", kAll).regret, 0.007);
  EXPECT_DOUBLE_EQ(PaperTable3("high", "WstReg").severity, 0.520);
  EXPECT_DOUBLE_EQ(PaperTable1(kHigh, "heldout-high").first, 0.333);
  EXPECT_TRUE(std::isnan(PaperTable2("high", kHighFlagged).collision_cost));
}

}  // namespace
}  // namespace hindsight::casestudy
