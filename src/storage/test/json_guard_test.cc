#include "storage/json_guard.h"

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

TEST(ParseBoundedJsonTest, AcceptsUpToTheDepthLimitAndRefusesDeeper) {
  EXPECT_NO_THROW(const Json j = ParseBoundedJson(Nested(kMaxJsonDepth), "x.json"));
  EXPECT_EQ(ErrorOf([] { const Json j = ParseBoundedJson(Nested(kMaxJsonDepth + 1), "x.json"); }),
            "x.json: JSON nested deeper than 64 levels: no hindsight format nests that deep");
}

TEST(ParseBoundedJsonTest, RefusesAHostileDepthWithoutCrashing) {
  const std::string text = R"({"a": )" + Nested(100000) + R"(, "b": 1})";
  EXPECT_THAT(ErrorOf([&] { const Json j = ParseBoundedJson(text, "x.json"); }),
              HasSubstr("nested deeper than 64 levels"));
}

TEST(ParseBoundedJsonTest, BuildsTheTreeNlohmannBuilds) {
  const std::string text =
      R"({"z": 1, "a": [1, -2, 18446744073709551615, 2.5e-3, "s\u00e9", true, null, {}, []],)"
      R"( "m": {"k": [[1], {"x": {"y": [false]}}]}, "e": ""})";
  const Json mine = ParseBoundedJson(text, "x.json");
  EXPECT_EQ(mine, Json::parse(text));
  EXPECT_EQ(mine.dump(), Json::parse(text).dump());  // key order kept
  EXPECT_EQ(ParseBoundedJson("3", "x.json"), Json(3));
}

TEST(ParseBoundedJsonTest, RefusesARepeatedKeyWithTheHint) {
  EXPECT_EQ(ErrorOf([] {
              const Json j = ParseBoundedJson(R"({"a": {"k": 1, "k": 2}})", "x.json",
                                              [] { return std::string("scene \"s\": "); });
            }),
            "x.json: scene \"s\": duplicate key \"k\" in one JSON object: keys must be unique");
  // Fuzz finding (issue 14): the key is quoted escaped.
  EXPECT_EQ(
      ErrorOf([] { const Json j = ParseBoundedJson("{\"b\\na\": 1, \"b\\na\": 2}", "x.json"); }),
      "x.json: duplicate key \"b\\na\" in one JSON object: keys must be unique");
  // The same key in two objects is fine.
  EXPECT_NO_THROW(const Json j = ParseBoundedJson(R"([{"k": 1}, {"k": 2}])", "x.json"));
}

// Regression (issue 14): nlohmann's callback parser scans an array at each
// object that ends inside it, so 10⁶ agents took 220 s to read; the builder
// is linear (this takes well under a second; quadratic, it took minutes).
TEST(ParseBoundedJsonTest, ManyObjectsInOneArrayParse) {
  std::string text = "[";
  for (int i = 0; i < 200000; ++i) text += (i ? ",{\"id\":" : "{\"id\":") + std::to_string(i) + "}";
  text += "]";
  const Json j = ParseBoundedJson(text, "x.json");
  ASSERT_EQ(j.size(), 200000u);
  EXPECT_EQ(j.back()["id"], 199999);
}

TEST(ParseBoundedJsonTest, SyntaxErrorsAreNlohmannsToWord) {
  EXPECT_THROW(const Json j = ParseBoundedJson("[1,", "x.json"), Json::parse_error);
  EXPECT_THROW(const Json j = ParseBoundedJson("[1e999]", "x.json"), Json::out_of_range);
  EXPECT_EQ(ErrorOf([] { const Json j = ParseJsonText("[1e999]", "x.json"); }),
            "x.json: not valid JSON: number overflow parsing '1e999'");
}

}  // namespace
}  // namespace hindsight
