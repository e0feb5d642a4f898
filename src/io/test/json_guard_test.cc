#include "io/json_guard.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/test/error_of.h"

namespace hindsight {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

std::string Nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(BriefJsonTest, ShortValuesAreTheirCompactJson) {
  const Json j = Json::parse(R"({"a": [1, 2.5, "x\"y"], "b": {}, "c": [], "d": null, "e": true})");
  EXPECT_EQ(BriefJson(j), R"({"a":[1,2.5,"x\"y"],"b":{},"c":[],"d":null,"e":true})");
  EXPECT_EQ(BriefJson(j), j.dump());
  EXPECT_EQ(BriefJson(Json(3)), "3");
  EXPECT_EQ(BriefJson(Json("s")), "\"s\"");
}

TEST(BriefJsonTest, LongValuesAreCutToTheBudget) {
  Json j = Json::array();
  for (int i = 0; i < 100; ++i) j.push_back({{"k", i}});
  const std::string full = j.dump();
  ASSERT_GT(full.size(), 60u);
  EXPECT_EQ(BriefJson(j), full.substr(0, 57) + "...");
  EXPECT_EQ(BriefJson(j, 10), full.substr(0, 7) + "...");
}

TEST(BriefJsonTest, DeepNestingCostsOnlyTheBudget) {
  // Built in place (no parser, no copies): dump() overflows the stack on
  // this; nlohmann's destructor does not recurse.
  Json j = Json::array();
  Json* innermost = &j;
  for (int i = 0; i < 100000; ++i) {
    innermost->push_back(Json::array());
    innermost = &innermost->back();
  }
  EXPECT_EQ(BriefJson(j), std::string(57, '[') + "...");
}

TEST(JsonDepthGuardTest, AcceptsUpToTheLimitAndRefusesDeeper) {
  EXPECT_NO_THROW(const Json j = Json::parse(Nested(kMaxJsonDepth), JsonDepthGuard("x.json")));
  EXPECT_EQ(ErrorOf([] {
              const Json j = Json::parse(Nested(kMaxJsonDepth + 1), JsonDepthGuard("x.json"));
            }),
            "x.json: JSON nested deeper than 64 levels: no hindsight format nests that deep");
}

TEST(JsonDepthGuardTest, RefusesAHostileDepthWithoutCrashing) {
  const std::string text = R"({"a": )" + Nested(100000) + R"(, "b": 1})";
  EXPECT_THAT(ErrorOf([&] { const Json j = Json::parse(text, JsonDepthGuard("x.json")); }),
              HasSubstr("nested deeper than 64 levels"));
}

}  // namespace
}  // namespace hindsight
