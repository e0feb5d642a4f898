#include "socialnav/study/format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/test/error_of.h"
#include "socialnav/study/deployments.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav::study {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

// The "close-proximity" case deployed with the rule-based planner (study seed 1).
const SocialNavDeployment& CloseProximityCase() {
  static const SocialNavDeployment d = [] {
    const socialnav::SocialNavRuleSampler planner;
    return Deploy(planner, "socialnav-rules", CaseSetups(1)[2], 50);
  }();
  return d;
}

// The error of parsing the close-proximity document after `edit`.
std::string ErrorAfter(const std::function<void(Json&)>& edit) {
  Json j = Json::parse(DeploymentToJson(CloseProximityCase()));
  edit(j);
  return ErrorOf([&] { ParseDeploymentJson(j.dump(), "x.json"); });
}

// Regression (issue 14): a value nested 10⁵ deep overflowed the stack.
TEST(FormatTest, RefusesDeepNestingWithOneLine) {
  std::string text = Json::parse(DeploymentToJson(CloseProximityCase())).dump();
  text.insert(1, "\"deep\":" + std::string(100000, '[') + std::string(100000, ']') + ",");
  EXPECT_EQ(ErrorOf([&] { ParseDeploymentJson(text, "x.json"); }),
            "x.json: JSON nested deeper than 64 levels: no hindsight format nests that deep");
}

// Fuzz finding (issue 14): a number beyond float64 escaped the reader as
// nlohmann's out_of_range exception instead of one InvalidInput line.
TEST(FormatTest, RefusesANumberBeyondFloat64WithOneLine) {
  std::string text = Json::parse(DeploymentToJson(CloseProximityCase())).dump();
  text.insert(1, "\"huge\":0.92e3085064,");
  EXPECT_EQ(ErrorOf([&] { ParseDeploymentJson(text, "x.json"); }),
            "x.json: not valid JSON: number overflow parsing '0.92e3085064'");
}

// Fuzz finding (issue 14): an id with a line break was quoted raw in every
// later message of the document, which then spanned two lines.
TEST(FormatTest, RefusesAnIdWithALineBreakQuotedEscaped) {
  EXPECT_EQ(ErrorAfter([](Json& j) {
              j["id"] = "case\nx";
              j["world"].erase("dt_s");
            }),
            "x.json: id = \"case\\nx\": must be printable without ',' (it is a --scene list item)");
}

// Fuzz finding (issue 14): the rules quoted user strings raw.
TEST(FormatTest, QuotesStringsEscapedInRuleMessages) {
  EXPECT_EQ(ErrorAfter([](Json& j) { j["planner"]["samples_digest"] = "fn\nv"; }),
            "x.json: deployment \"case-close-proximity\": planner.samples_digest = \"fn\\nv\": "
            "must be \"fnv1a64:\" and 16 hex digits");
}

TEST(FormatTest, ADeploymentRoundTripsByteForByte) {
  const SocialNavDeployment& d = CloseProximityCase();
  EXPECT_EQ(ValidateDeployment(d), "");
  const std::string text = DeploymentToJson(d);
  const SocialNavDeployment back = ParseDeploymentJson(text, "x.json");
  EXPECT_EQ(DeploymentToJson(back), text);
  EXPECT_EQ(back.id, "case-close-proximity");
  EXPECT_EQ(back.kind, DeploymentKind::kCase);
  EXPECT_EQ(back.case_name, "close-proximity");
  EXPECT_EQ(back.robot_headings_rad, d.robot_headings_rad);
  EXPECT_EQ(back.human_positions_m.size(), 7u);
  EXPECT_EQ(back.sample_seed, d.sample_seed);
  EXPECT_EQ(back.samples_digest, d.samples_digest);
  EXPECT_EQ(back.intended_human_goal, socialnav::HumanGoal::kRight);
  // Pretty-printed documents parse to the same deployment.
  EXPECT_EQ(DeploymentToJson(ParseDeploymentJson(DeploymentToJson(d, 2), "x.json")), text);
}

TEST(FormatTest, KeysComeInTheDocumentedOrder) {
  const Json j = Json::parse(DeploymentToJson(CloseProximityCase()));
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.push_back(key);
  EXPECT_EQ(keys,
            (std::vector<std::string>{"format", "id", "kind", "case", "seed", "world", "context",
                                      "planner", "executed_robot", "observed_human", "outcome"}));
}

TEST(FormatTest, UnknownKeysAreIgnored) {
  EXPECT_EQ(ErrorAfter([](Json& j) { j["my_notes"] = {{"operator", "ana"}}; }), "");
}

TEST(FormatTest, ErrorsNameTheSourceTheDeploymentAndTheField) {
  EXPECT_EQ(ErrorAfter([](Json& j) { j["format"] = "hindsight.socialnav/0"; }),
            "x.json: format = \"hindsight.socialnav/0\": must be \"hindsight.socialnav/1\"");
  EXPECT_EQ(ErrorAfter([](Json& j) { j["context"]["behaviour_cue"] = 1.5; }),
            "x.json: deployment \"case-close-proximity\": context.behaviour_cue = 1.5: must be in "
            "[0, 1]");
  EXPECT_THAT(ErrorAfter([](Json& j) { j["context"].erase("robot_goal"); }),
              HasSubstr("context.robot_goal = <missing>: required"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["context"]["robot_goal"] = 2; }),
              HasSubstr("context.robot_goal = 2: must be 0 or 1"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["context"]["robot_goal"] = 0.5; }),
              HasSubstr("context.robot_goal = 0.5: must be an integer"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["kind"] = "sim"; }),
              HasSubstr("kind = \"sim\": must be \"case\", \"random\" or \"real\""));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["seed"] = -1; }),
              HasSubstr("seed = -1: must be an integer in [0, 2^64)"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["planner"]["executed_sample"] = 50; }),
              HasSubstr("planner.executed_sample = 50: must be in [0, num_samples = 50)"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["planner"]["executed_rule"] = "mean"; }),
              HasSubstr("planner.executed_rule = \"mean\": must be \"most-likely-sample\""));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["planner"]["samples_digest"] = "abc"; }),
              HasSubstr("planner.samples_digest = \"abc\""));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["planner"]["human_goal_fractions"]["left"] = 0.5; }),
              HasSubstr("planner.human_goal_fractions sum to"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["planner"]["human_goal_fractions"]["left"] = 0.011; }),
              HasSubstr("must be a count of samples / num_samples = 50"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["planner"]["predicted_human_goal"] = "left"; }),
              HasSubstr("planner.predicted_human_goal = \"left\": must be the most frequent goal"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["executed_robot"]["headings_rad"].erase(0); }),
              HasSubstr("executed_robot.headings_rad = ["));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["observed_human"]["headings_rad"][2] = "x"; }),
              HasSubstr("observed_human.headings_rad[2] = \"x\": must be a number"));
  EXPECT_THAT(ErrorAfter([](Json& j) {
                j["observed_human"]["positions_m"][0] = {6.5, 0.0};
              }),
              HasSubstr("observed_human.positions_m[0] = [6.5, 0]: must be the world's human "
                        "start [6, 0]"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["observed_human"]["positions_m"][3][1] = 0.25; }),
              HasSubstr("the constant-speed walker's position of the headings"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["outcome"]["min_distance_m"] = 2.0; }),
              HasSubstr("outcome.min_distance_m = 2: expected"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["outcome"]["close_proximity"] = false; }),
              HasSubstr("outcome.close_proximity = false: expected true"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["outcome"]["mispredicted"] = false; }),
              HasSubstr("outcome.mispredicted = false: expected true"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["outcome"]["human_goal"] = "left"; }),
              HasSubstr("outcome.human_goal = \"left\": expected \"right\""));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["world"]["human_start"][0] = 5.0; }),
              HasSubstr("world.human_start = [5.0,0.0,3.141592653589793]: expected "
                        "[6.0,0.0,3.141592653589793]"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["kind"] = "real"; }),
              HasSubstr("track = <missing>: required"));
  EXPECT_THAT(ErrorAfter([](Json& j) { j["id"] = "a,b"; }),
              HasSubstr("id = \"a,b\": must be printable without ','"));
}

TEST(FormatTest, TextThatIsNotADocumentIsRefusedInOneLine) {
  EXPECT_THAT(ErrorOf([] { ParseDeploymentJson("{\"format\": NaN}", "x.json"); }),
              HasSubstr("x.json: not valid JSON"));
  EXPECT_THAT(ErrorOf([] { ParseDeploymentJson("[1, 2]", "x.json"); }),
              HasSubstr("must be a JSON object"));
  EXPECT_THAT(ErrorOf([] { ParseDeploymentJson("{}", "x.json"); }),
              HasSubstr("x.json: format = <missing>: required"));
}

TEST(FormatTest, DeploymentToJsonRefusesAnInvalidDeployment) {
  SocialNavDeployment d = CloseProximityCase();
  d.num_samples = 0;
  EXPECT_THAT(ErrorOf([&] { DeploymentToJson(d); }),
              HasSubstr("deployment \"case-close-proximity\": planner.num_samples = 0"));
}

TEST(FormatTest, NamesParse) {
  EXPECT_EQ(ParseDeploymentKind("real"), DeploymentKind::kReal);
  EXPECT_EQ(ToString(DeploymentKind::kRandom), "random");
  EXPECT_THAT(ErrorOf([] { ParseDeploymentKind("Real"); }), HasSubstr("kind = \"Real\""));
  EXPECT_EQ(ParseHumanGoal("right"), socialnav::HumanGoal::kRight);
  EXPECT_THAT(ErrorOf([] { ParseHumanGoal("up"); }), HasSubstr("human goal = \"up\""));
}

TEST(FormatTest, TheDocumentedExampleIsValid) {
  // docs/socialnav.md shows a complete document; it must stay valid.
  std::ifstream in(std::string(HINDSIGHT_SOURCE_DIR) + "/docs/socialnav.md");
  ASSERT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t start = doc.find("```json\n");
  ASSERT_NE(start, std::string::npos);
  const std::size_t end = doc.find("```", start + 8);
  const SocialNavDeployment d =
      ParseDeploymentJson(doc.substr(start + 8, end - start - 8), "docs/socialnav.md");
  EXPECT_EQ(d.kind, DeploymentKind::kCase);
}

}  // namespace
}  // namespace hindsight::socialnav::study
