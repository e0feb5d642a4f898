#include "driving/io/deployment_json.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/test/error_of.h"
#include "driving/log/test/small_deployment.h"

namespace hindsight {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;
using testing::SmallDeployment;
using Json = nlohmann::ordered_json;

std::string ParseError(std::string_view text, const std::string& source = "demo.json") {
  try {
    ParseDeploymentJson(text, source);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "-" + name);
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(DeploymentJsonTest, RoundTripIsByteIdentical) {
  const Deployment d = SmallDeployment();
  const std::string text = WriteDeploymentJson(d);
  const Deployment back = ParseDeploymentJson(text, "mem");
  EXPECT_EQ(back, d);
  EXPECT_EQ(WriteDeploymentJson(back), text);
}

TEST(DeploymentJsonTest, OptionalClosedLoopAndProvenanceRoundTrip) {
  Deployment d = SmallDeployment();
  const std::string plain = WriteDeploymentJson(d);
  EXPECT_EQ(plain.find("closed_loop"), std::string::npos);  // absent when empty
  EXPECT_EQ(plain.find("provenance"), std::string::npos);
  d.closed_loop = {{"frames_in_collision", 0}, {"progress_m", 101.25}};
  d.provenance = {{"template", "merge"}};
  const std::string text = WriteDeploymentJson(d);
  EXPECT_THAT(text, HasSubstr(R"("closed_loop":{"frames_in_collision":0.0,"progress_m":101.25})"));
  EXPECT_THAT(text, HasSubstr(R"("provenance":{"template":"merge"})"));
  EXPECT_EQ(ParseDeploymentJson(text, "t.json"), d);
  EXPECT_EQ(WriteDeploymentJson(ParseDeploymentJson(text, "t.json")), text);
}

TEST(DeploymentJsonTest, RejectsBadClosedLoopAndProvenance) {
  Deployment d = SmallDeployment();
  const std::string text = WriteDeploymentJson(d);
  const std::string head = text.substr(0, text.size() - 1);
  EXPECT_THAT(
      ErrorOf([&] { ParseDeploymentJson(head + R"(,"closed_loop":{"x":"a"}})", "t.json"); }),
      HasSubstr("closed_loop.x"));
  EXPECT_THAT(ErrorOf([&] { ParseDeploymentJson(head + R"(,"provenance":{"k":1}})", "t.json"); }),
              HasSubstr("provenance.k"));
  d.closed_loop = {{"a", 1.0}, {"a", 2.0}};
  EXPECT_THAT(ErrorOf([&] { ValidateDeployment(d, "mem"); }), HasSubstr("duplicate measure"));
}

TEST(DeploymentJsonTest, WritesKeysInDesignOrder) {
  const Json doc = Json::parse(WriteDeploymentJson(SmallDeployment()));
  std::vector<std::string> keys;
  for (const auto& [k, v] : doc.items()) keys.push_back(k);
  EXPECT_THAT(keys, ::testing::ElementsAre("format", "scene", "dt_s", "seed", "map", "agents",
                                           "states", "reward", "replans"));
  const Json& lane1 = doc["map"]["lanes"][1];
  EXPECT_TRUE(lane1["left"].is_null());
  EXPECT_TRUE(lane1["successors"].is_array());
  EXPECT_FALSE(lane1.contains("speed_limit_mps"));
  EXPECT_TRUE(doc["states"]["a2"][3].is_null());
  EXPECT_FALSE(doc["replans"][1].contains("predicted_rewards"));
}

TEST(DeploymentJsonTest, PrettyPrintedParsesToTheSameScene) {
  const Deployment d = SmallDeployment();
  EXPECT_EQ(ParseDeploymentJson(WriteDeploymentJson(d, 2), "mem"), d);
}

TEST(DeploymentJsonTest, KeepsRewardParamsInFileOrderAndIgnoresUnknownKeys) {
  Json doc = Json::parse(WriteDeploymentJson(SmallDeployment()));
  doc["reward"]["params"] = Json{{"w_progress", 0.5}, {"w_collision", 3}};
  doc["robot_firmware"] = "v1.2";  // unknown keys are ignored
  doc["agents"][1]["color"] = "red";
  const Deployment d = ParseDeploymentJson(doc.dump(), "mem");
  ASSERT_EQ(d.reward.params.size(), 2u);
  EXPECT_EQ(d.reward.params[0].first, "w_progress");
  EXPECT_EQ(d.reward.params[1].second, 3.0);
}

TEST(DeploymentJsonTest, AcceptsOptionalAndDegenerateParts) {
  Json doc = Json::parse(WriteDeploymentJson(SmallDeployment()));
  doc["map"]["lanes"] = Json::array();
  doc["states"].erase("a1");            // missing from states: zero rows
  doc["states"]["a2"] = Json::array();  // no rows at all
  doc["replans"][0].erase("predictions");
  doc["replans"][0].erase("predicted_rewards");
  doc["replans"][1]["predictions"] = nullptr;  // null = absent
  doc["replans"][1]["step"] = 19;              // horizon past the end of the log
  doc["agents"][1].erase("ego");               // ego defaults to false
  doc["reward"].erase("params");
  const Deployment d = ParseDeploymentJson(doc.dump(), "mem");
  EXPECT_EQ(d.agents[1].num_rows(), 0u);
  EXPECT_TRUE(d.replans[0].predictions.empty());
  EXPECT_FALSE(d.replans[0].predicted_rewards.has_value());
  EXPECT_EQ(ParseDeploymentJson(WriteDeploymentJson(d), "mem"), d);
}

TEST(DeploymentJsonTest, SortsPredictionsIntoAgentsOrder) {
  Deployment d = SmallDeployment();
  HumanPrediction p = d.replans[0].predictions[0];
  p.agent = 2;
  d.replans[0].predictions.push_back(p);
  Json doc = Json::parse(WriteDeploymentJson(d));
  Json& preds = doc["replans"][0]["predictions"];
  Json reversed = Json::object();
  reversed["a2"] = preds["a2"];
  reversed["a1"] = preds["a1"];
  preds = reversed;
  EXPECT_EQ(ParseDeploymentJson(doc.dump(), "mem"), d);
}

struct BadJsonCase {
  const char* name;
  std::function<void(Json&)> mutate;
  std::vector<const char*> expected;
};

class ParseDeploymentJsonRejects : public ::testing::TestWithParam<BadJsonCase> {};

TEST_P(ParseDeploymentJsonRejects, WithOneClearLine) {
  Json doc = Json::parse(WriteDeploymentJson(SmallDeployment("truck-0007")));
  GetParam().mutate(doc);
  const std::string message = ParseError(doc.dump());
  ASSERT_NE(message, "") << "accepted";
  for (const char* s : GetParam().expected) EXPECT_THAT(message, HasSubstr(s));
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Rules, ParseDeploymentJsonRejects,
    ::testing::Values(
        BadJsonCase{"WrongFormat", [](Json& j) { j["format"] = "hindsight.deployment/2"; },
                    {"demo.json: scene \"truck-0007\": format = \"hindsight.deployment/2\": "
                     "must be \"hindsight.deployment/1\""}},
        BadJsonCase{"MissingFormat", [](Json& j) { j.erase("format"); },
                    {"demo.json: scene \"truck-0007\": format = <missing>"}},
        BadJsonCase{"WrongFormatWithoutAStringScene",
                    [](Json& j) {
                      j["format"] = 1;
                      j["scene"] = 7;
                    },
                    {"demo.json: format = 1: must be \"hindsight.deployment/1\""}},
        BadJsonCase{"NotAnObject", [](Json& j) { j = Json::array({1, 2}); },
                    {"demo.json: (document) = [1,2]: must be a JSON object"}},
        BadJsonCase{"MissingScene", [](Json& j) { j.erase("scene"); },
                    {"demo.json: scene = <missing>: required field"}},
        BadJsonCase{"MissingDt", [](Json& j) { j.erase("dt_s"); },
                    {"demo.json: scene \"truck-0007\": dt_s = <missing>: required field"}},
        BadJsonCase{"MissingSeed", [](Json& j) { j.erase("seed"); }, {"seed = <missing>"}},
        BadJsonCase{"MissingMap", [](Json& j) { j.erase("map"); }, {"map = <missing>"}},
        BadJsonCase{"MissingLanes", [](Json& j) { j["map"].erase("lanes"); },
                    {"map.lanes = <missing>"}},
        BadJsonCase{"MissingAgents", [](Json& j) { j.erase("agents"); }, {"agents = <missing>"}},
        BadJsonCase{"MissingStates", [](Json& j) { j.erase("states"); }, {"states = <missing>"}},
        BadJsonCase{"MissingReward", [](Json& j) { j.erase("reward"); }, {"reward = <missing>"}},
        BadJsonCase{"MissingRewardName", [](Json& j) { j["reward"].erase("name"); },
                    {"reward.name = <missing>"}},
        BadJsonCase{"MissingReplans", [](Json& j) { j.erase("replans"); },
                    {"replans = <missing>"}},
        BadJsonCase{"MissingAgentWidth", [](Json& j) { j["agents"][1].erase("width_m"); },
                    {"agents[1].width_m = <missing>"}},
        BadJsonCase{"MissingAgentType", [](Json& j) { j["agents"][2].erase("type"); },
                    {"agents[2].type = <missing>"}},
        BadJsonCase{"MissingLaneCenterline", [](Json& j) { j["map"]["lanes"][0].erase("centerline"); },
                    {"map.lanes[0].centerline = <missing>"}},
        BadJsonCase{"MissingExecuted", [](Json& j) { j["replans"][1].erase("executed"); },
                    {"replans[1].executed = <missing>"}},
        BadJsonCase{"MissingCandidates", [](Json& j) { j["replans"][0].erase("candidates"); },
                    {"replans[0].candidates = <missing>"}},
        BadJsonCase{"MissingProbs", [](Json& j) { j["replans"][0]["predictions"]["a1"].erase("probs"); },
                    {"replans[0].predictions.a1.probs = <missing>"}},
        // Limits (issue 14: accepted, then the reward overflowed in score).
        BadJsonCase{"HugeCandidateSpeed",
                    [](Json& j) { j["replans"][0]["candidates"][0][0][3] = 1e308; },
                    {"replans[0].candidates[0][0] = [", "1e+308]: must be 4 finite numbers: |x|, "
                     "|y| <= 1e+07 m, |heading| <= 1e+06 rad, |speed| <= 1000 m/s"}},
        BadJsonCase{"FarAwayState", [](Json& j) { j["states"]["a1"][0][0] = 2e7; },
                    {"states.a1[0] = [20000000, ", "|x|, |y| <= 1e+07 m"}},
        BadJsonCase{"FarAwayModePoint",
                    [](Json& j) { j["replans"][0]["predictions"]["a1"]["modes"][0][0][1] = -1e9; },
                    {"replans[0].predictions.a1.modes[0][0] = [", "|x|, |y| <= 1e+07 m"}},
        BadJsonCase{"TinyDt", [](Json& j) { j["dt_s"] = 1e-320; },
                    {"dt_s = 1e-320: must be in [0.0001, 10000] s"}},
        BadJsonCase{"HugeAgent", [](Json& j) { j["agents"][1]["length_m"] = 5000; },
                    {"agents[1].length_m = 5000: must be <= 1000 m"}},
        BadJsonCase{"HugeLaneWidth", [](Json& j) { j["map"]["lanes"][0]["width_m"] = 1e4; },
                    {"map.lanes[0].width_m = 10000: must be <= 1000 m"}},
        BadJsonCase{"HugeRewardParam", [](Json& j) { j["reward"]["params"]["w_lane"] = 1e300; },
                    {"reward.params.w_lane = 1e+300: must be within ±1e+06"}},
        BadJsonCase{"HugePredictedReward",
                    [](Json& j) { j["replans"][0]["predicted_rewards"][0] = -1e200; },
                    {"replans[0].predicted_rewards[0] = -1e+200: must be within ±1e+15"}},
        BadJsonCase{"TooManyAgents",
                    [](Json& j) {
                      for (int i = 0; i <= 10000; ++i)
                        j["agents"].push_back({{"id", "h" + std::to_string(i)},
                                               {"type", "vehicle"},
                                               {"length_m", 4.0},
                                               {"width_m", 2.0}});
                    },
                    {"agents = [10004 agents]: at most 10000 agents a scene"}},
        // Fuzz findings (issue 14): read, then refused by score.
        BadJsonCase{"UnknownRewardParameter",
                    [](Json& j) { j["reward"]["params"]["w_cullision"] = 10; },
                    {"reward.params.w_cullision = 10: not a parameter of reward \"tpp\""}},
        BadJsonCase{"UnregisteredReward", [](Json& j) { j["reward"]["name"] = "tpp2"; },
                    {"reward.name = \"tpp2\": not a registered reward"}},
        BadJsonCase{"SceneWithALineBreak", [](Json& j) { j["scene"] = "truck\n0007"; },
                    {"demo.json: scene = \"truck\\n0007\": must not contain control characters"}},
        BadJsonCase{"SeedBelowInt64", [](Json& j) { j["seed"] = -9223372036854775809.0; },
                    {"seed = -9.223372036854776e+18: must fit in a signed 64-bit integer"}},
        BadJsonCase{"StringForNumber", [](Json& j) { j["dt_s"] = "0.1"; },
                    {"dt_s = \"0.1\": must be a number"}},
        BadJsonCase{"StringInStateRow", [](Json& j) { j["states"]["a1"][2][1] = "north"; },
                    {"states.a1[2][1] = \"north\": must be a number"}},
        BadJsonCase{"FractionalSeed", [](Json& j) { j["seed"] = 7.5; },
                    {"seed = 7.5: must be an integer"}},
        BadJsonCase{"FloatSeed", [](Json& j) { j["seed"] = 7.0; },
                    {"seed = 7.0: must be an integer"}},
        BadJsonCase{"FractionalStep", [](Json& j) { j["replans"][0]["step"] = 2.5; },
                    {"replans[0].step = 2.5: must be an integer"}},
        BadJsonCase{"BoolEgoIsString", [](Json& j) { j["agents"][0]["ego"] = "yes"; },
                    {"agents[0].ego = \"yes\": must be true or false"}},
        BadJsonCase{"ShortStateRow", [](Json& j) { j["states"]["ego"][4] = Json::array({1, 2, 3}); },
                    {"states.ego[4] = [1,2,3]: must be a row of 4 numbers"}},
        BadJsonCase{"LongStateRow",
                    [](Json& j) { j["states"]["a1"][0] = Json::array({1, 2, 3, 4, 5}); },
                    {"states.a1[0] = [1,2,3,4,5]: must be a row of 4 numbers"}},
        BadJsonCase{"RaggedCandidates", [](Json& j) { j["replans"][1]["candidates"][2].erase(4); },
                    {"replans[1].candidates[2] = 4 rows", "candidates[0] has 5"}},
        BadJsonCase{"CandidateRowOf3",
                    [](Json& j) { j["replans"][0]["candidates"][1][0] = Json::array({1, 2, 3}); },
                    {"replans[0].candidates[1][0] = [1,2,3]: must be a row of 4 numbers"}},
        BadJsonCase{"EmptyCandidateRows",
                    [](Json& j) {
                      for (auto& c : j["replans"][0]["candidates"]) c = Json::array();
                    },
                    {"replans[0].candidates[0] = 0 rows", "H >= 1"}},
        BadJsonCase{"NoCandidates", [](Json& j) { j["replans"][0]["candidates"] = Json::array(); },
                    {"replans[0].candidates = 0 candidates: must have at least 1 candidate"}},
        BadJsonCase{"ModeRowsNotH",
                    [](Json& j) { j["replans"][0]["predictions"]["a1"]["modes"][1].erase(0); },
                    {"replans[0].predictions.a1.modes[1] = 4 rows", "H = 5"}},
        BadJsonCase{"ModeRowOf3",
                    [](Json& j) {
                      j["replans"][0]["predictions"]["a1"]["modes"][0][2] = Json::array({1, 2, 3});
                    },
                    {"replans[0].predictions.a1.modes[0][2] = [1,2,3]: must be a row of 2 numbers"}},
        BadJsonCase{"ProbsCountNotModes",
                    [](Json& j) { j["replans"][1]["predictions"]["a1"]["probs"].push_back(0.1); },
                    {"replans[1].predictions.a1.probs = 3 values", "one probability per mode"}},
        BadJsonCase{"ExecutedOutOfRange", [](Json& j) { j["replans"][1]["executed"] = 120; },
                    {"demo.json: scene \"truck-0007\": replans[1].executed = 120: must be in "
                     "[0, 3) (the number of candidates)"}},
        BadJsonCase{"PredictionForUnknownAgent",
                    [](Json& j) {
                      auto& p = j["replans"][0]["predictions"];
                      p["a9"] = p["a1"];
                    },
                    {"replans[0].predictions.a9 = ", "no agent with this id"}},
        BadJsonCase{"PredictionForEgo",
                    [](Json& j) {
                      auto& p = j["replans"][0]["predictions"];
                      p["ego"] = p["a1"];
                    },
                    {"replans[0].predictions.ego", "the ego has no predictions"}},
        BadJsonCase{"StepPastTheLog", [](Json& j) { j["replans"][1]["step"] = 20; },
                    {"replans[1].step = 20: must be < 20"}},
        BadJsonCase{"NullEgoRowAtReplan", [](Json& j) { j["states"]["ego"][10] = nullptr; },
                    {"states.ego[10] = null", "replans[1].step = 10"}},
        BadJsonCase{"NoEgo", [](Json& j) { j["agents"][0]["ego"] = false; },
                    {"agents[].ego = true for 0 agents"}},
        BadJsonCase{"TwoEgos", [](Json& j) { j["agents"][2]["ego"] = true; },
                    {"true for 2 agents"}},
        BadJsonCase{"DuplicateAgentIds", [](Json& j) { j["agents"][2]["id"] = "a1"; },
                    {"agents[2].id = \"a1\": duplicate agent id"}},
        BadJsonCase{"StatesForUnknownAgent",
                    [](Json& j) { j["states"]["ghost"] = Json::array(); },
                    {"states.ghost = []: no agent with this id in agents"}},
        BadJsonCase{"ZeroDt", [](Json& j) { j["dt_s"] = 0; }, {"dt_s = 0: must be > 0"}},
        BadJsonCase{"NegativeAgentLength", [](Json& j) { j["agents"][1]["length_m"] = -4.2; },
                    {"agents[1].length_m = -4.2: must be > 0"}},
        BadJsonCase{"ZeroAgentWidth", [](Json& j) { j["agents"][0]["width_m"] = 0; },
                    {"agents[0].width_m = 0: must be > 0"}},
        BadJsonCase{"ZeroLaneWidth", [](Json& j) { j["map"]["lanes"][0]["width_m"] = 0.0; },
                    {"map.lanes[0].width_m = 0: must be > 0"}},
        BadJsonCase{"UnknownLeftLane", [](Json& j) { j["map"]["lanes"][0]["left"] = "l9"; },
                    {"map.lanes[0].left = \"l9\": no lane with this id"}},
        BadJsonCase{"UnknownRightLane", [](Json& j) { j["map"]["lanes"][1]["right"] = "lx"; },
                    {"map.lanes[1].right = \"lx\""}},
        BadJsonCase{"UnknownSuccessor",
                    [](Json& j) { j["map"]["lanes"][1]["successors"] = Json::array({"l4"}); },
                    {"map.lanes[1].successors[0] = \"l4\": no lane with this id"}},
        BadJsonCase{"SuccessorNotString",
                    [](Json& j) { j["map"]["lanes"][1]["successors"] = Json::array({4}); },
                    {"map.lanes[1].successors[0] = 4: must be a string"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ParseDeploymentJsonTest, RejectsNonFiniteNumbersWithPosition) {
  std::string text = WriteDeploymentJson(SmallDeployment());
  const std::string key = "\"dt_s\":0.1";
  text.replace(text.find(key), key.size(), "\"dt_s\":1e999");
  const std::string message = ParseError(text);
  EXPECT_THAT(message, HasSubstr("demo.json: "));
  EXPECT_THAT(message, HasSubstr("1e999"));
  EXPECT_THAT(message, HasSubstr("line 1, column"));
  EXPECT_THAT(message, HasSubstr("finite"));
}

// What Python's json.dump writes for float('nan') and float('inf').
TEST(ParseDeploymentJsonTest, RejectsNanAndInfinityLiteralsWithPositionAndScene) {
  const std::string text = WriteDeploymentJson(SmallDeployment("py-0001"));
  const std::string key = "\"dt_s\":0.1";
  const std::size_t at = text.find(key) + key.size() - 3;  // where the number starts
  for (const char* literal : {"NaN", "-NaN", "Infinity", "-Infinity"}) {
    SCOPED_TRACE(literal);
    std::string bad = text;
    bad.replace(at, 3, literal);
    EXPECT_EQ(ParseError(bad),
              fmt::format("demo.json: scene \"py-0001\": line 1, column {}: {} is not a number "
                          "in JSON: numbers must be finite",
                          at + 1, literal));
  }
  // Deep in a pretty-printed document: the line and column of the literal.
  std::string pretty = WriteDeploymentJson(SmallDeployment("py-0002"), 1);
  const std::size_t row = pretty.find("\"states\"");
  const std::size_t number = pretty.find_first_of("-0123456789", pretty.find('[', row));
  const std::size_t end = pretty.find_first_of(",\n", number);
  pretty.replace(number, end - number, "-Infinity");
  const std::size_t line = 1 + std::count(pretty.begin(), pretty.begin() + number, '\n');
  const std::size_t column = number - pretty.rfind('\n', number);
  EXPECT_EQ(ParseError(pretty),
            fmt::format("demo.json: scene \"py-0002\": line {}, column {}: -Infinity is not a "
                        "number in JSON: numbers must be finite",
                        line, column));
  // Before the scene id is known, the message has no scene; other bad
  // literals keep nlohmann's message.
  EXPECT_EQ(ParseError("[NaN]"),
            "demo.json: line 1, column 2: NaN is not a number in JSON: numbers must be finite");
  EXPECT_THAT(ParseError("{\"scene\": \"x\", \"dt_s\": Nope}"),
              HasSubstr("demo.json: not valid JSON: parse error at line 1, column"));
}

// Regression (issue 14): a value nested 10⁵ deep under a checked field
// killed import/score with SIGSEGV (the error message quoted it with a
// recursive dump(), and the parser copied it recursively).
TEST(ParseDeploymentJsonTest, RefusesDeepNestingWithOneLine) {
  const std::string good = WriteDeploymentJson(SmallDeployment());
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(ParseError(deep),
            "demo.json: JSON nested deeper than 64 levels: no hindsight format "
            "nests that deep");
  for (const std::string field : {"scene", "seed", "dt_s"}) {
    Json j = Json::parse(good);
    j[field] = nullptr;
    std::string text = j.dump();
    const std::string key = "\"" + field + "\":null";
    text.replace(text.find(key), key.size(), "\"" + field + "\":" + deep);
    EXPECT_THAT(ParseError(text), HasSubstr("JSON nested deeper than 64 levels")) << field;
  }
}

TEST(ParseDeploymentJsonTest, RejectsTruncatedTextWithPosition) {
  const std::string text = WriteDeploymentJson(SmallDeployment());
  const std::string message = ParseError(text.substr(0, text.size() / 2));
  EXPECT_THAT(message, HasSubstr("demo.json: not valid JSON: parse error at line 1, column"));
  EXPECT_THAT(ParseError("this is not json"), HasSubstr("demo.json: not valid JSON"));
  EXPECT_THAT(ParseError(""), HasSubstr("demo.json: not valid JSON"));
}

TEST(DeploymentFileReaderTest, ReadsOnePrettyDocument) {
  const auto path = TempPath("one.json");
  WriteText(path, WriteDeploymentJson(SmallDeployment(), 2));
  const auto scenes = ReadDeploymentFile(path);
  ASSERT_EQ(scenes.size(), 1u);
  EXPECT_EQ(scenes[0], SmallDeployment());
  std::filesystem::remove(path);
}

TEST(DeploymentFileReaderTest, ReadsJsonLinesOneSceneAtATime) {
  const auto path = TempPath("many.jsonl");
  const std::vector<Deployment> scenes = {SmallDeployment("s1"), SmallDeployment("s2"),
                                          SmallDeployment("s3")};
  WriteDeploymentFile(path, scenes);
  {  // blank lines are skipped
    std::ofstream(path, std::ios::app) << "\n  \n";
  }
  DeploymentFileReader reader(path);
  Deployment d;
  for (const Deployment& expected : scenes) {
    ASSERT_TRUE(reader.Next(&d));
    EXPECT_EQ(d, expected);
  }
  EXPECT_FALSE(reader.Next(&d));
  std::filesystem::remove(path);
}

TEST(DeploymentFileReaderTest, NamesTheLineOfABadScene) {
  const auto path = TempPath("bad.jsonl");
  Deployment bad = SmallDeployment("s3");
  std::string line = WriteDeploymentJson(bad);
  const std::string key = "\"executed\":2";
  line.replace(line.find(key), key.size(), "\"executed\":7");
  WriteText(path, WriteDeploymentJson(SmallDeployment("s1")) + "\n\n" +
                      WriteDeploymentJson(SmallDeployment("s2")) + "\n" + line + "\n");
  try {
    ReadDeploymentFile(path);
    FAIL() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ":4: scene \"s3\": replans[1].executed = 7"));
  }
  std::filesystem::remove(path);
}

// Issue 14: a 200 MB single-line JSON peaked at 3.4 GB in the parser; a
// line over LogLimits::kMaxDocumentBytes is refused once that much is read,
// and a scene document that large is refused before parsing.
TEST(DeploymentFileReaderTest, ALineOverTheDocumentLimitIsRefusedWithItsNumber) {
  const auto path = TempPath("huge.jsonl");
  {
    std::ofstream out(path, std::ios::binary);
    out << WriteDeploymentJson(SmallDeployment("s1")) << "\n";
    out << "[" << std::string(LogLimits::kMaxDocumentBytes, ' ') << "]\n";
  }
  DeploymentFileReader reader(path);
  Deployment d;
  ASSERT_TRUE(reader.Next(&d));
  EXPECT_EQ(ErrorOf([&] { reader.Next(&d); }),
            path.string() +
                ":2: the line is over 64 MiB, the most one scene's document may hold "
                "(docs/format.md \"Limits\"): split the log into shorter scenes");
  std::filesystem::remove(path);
  EXPECT_THAT(ParseError(std::string(LogLimits::kMaxDocumentBytes + 1, ' ')),
              HasSubstr("demo.json: the document (67108865 bytes) is over 64 MiB"));
}

// Lines are read in chunks: a line longer than a chunk, a last line without
// '\n' and blank lines between scenes all read as before.
TEST(DeploymentFileReaderTest, ReadsLongLinesAndALastLineWithoutANewline) {
  const auto path = TempPath("long.jsonl");
  Deployment big = SmallDeployment("big");
  big.provenance.emplace_back("note", std::string(200000, 'x'));
  WriteText(path,
            WriteDeploymentJson(big) + "\n\n \n" + WriteDeploymentJson(SmallDeployment("s2")));
  const std::vector<Deployment> scenes = ReadDeploymentFile(path);
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_EQ(scenes[0].provenance.back().second.size(), 200000u);
  EXPECT_EQ(scenes[1].scene, "s2");
  std::filesystem::remove(path);
}

TEST(DeploymentFileReaderTest, MissingFileIsAnIoError) {
  EXPECT_THROW(DeploymentFileReader("/nonexistent/scenes.jsonl"), IoError);
}

// Issue 14: a 0-byte .json imported as "0 scenes added" and created an
// empty store; a file without a scene is an error.
TEST(DeploymentFileReaderTest, AFileWithoutASceneIsRefused) {
  const auto path = TempPath("empty.jsonl");
  WriteText(path, "\n  \n");
  EXPECT_EQ(ErrorOf([&] { ReadDeploymentFile(path); }),
            path.string() +
                ": no scene in the file (only blank lines): a .json holds one scene, a .jsonl one "
                "a line");
  WriteText(path, "");
  EXPECT_THAT(ErrorOf([&] { ReadDeploymentFile(path); }),
              HasSubstr("no scene in the file (it is empty)"));
  std::filesystem::remove(path);
}

TEST(WriteDeploymentFileTest, JsonFileHoldsExactlyOneScene) {
  const std::vector<Deployment> two = {SmallDeployment("a"), SmallDeployment("b")};
  EXPECT_THROW(WriteDeploymentFile(TempPath("two.json"), two), InvalidInput);
}

TEST(WriteDeploymentJsonTest, RejectsAnInvalidModel) {
  Deployment d = SmallDeployment();
  d.replans[0].executed = 5;
  EXPECT_THROW(WriteDeploymentJson(d), InvalidInput);
}

TEST(DocsExampleTest, MinimalSceneParses) {
  const auto scenes = ReadDeploymentFile(std::filesystem::path(HINDSIGHT_SOURCE_DIR) /
                                         "docs/examples/minimal_scene.json");
  ASSERT_EQ(scenes.size(), 1u);
  const Deployment& d = scenes[0];
  EXPECT_EQ(d.agents.size(), 3u);
  EXPECT_EQ(d.map.lanes.size(), 2u);
  ASSERT_EQ(d.replans.size(), 2u);
  EXPECT_EQ(d.replans[0].num_candidates, 3);
  EXPECT_EQ(d.replans[0].horizon, 10);
  EXPECT_EQ(d.replans[0].predictions.size(), 2u);
  EXPECT_TRUE(d.replans[0].predicted_rewards.has_value());
  EXPECT_EQ(ParseDeploymentJson(WriteDeploymentJson(d), "mem"), d);
}

// Every ```json block of docs/format.md is a complete, valid scene, so the
// docs cannot rot.
TEST(DocsExampleTest, InlineExampleOfTheFormatDocParses) {
  const auto path = std::filesystem::path(HINDSIGHT_SOURCE_DIR) / "docs/format.md";
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << path;
  const std::string md{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<Deployment> examples;
  const std::string open = "```json\n", close = "\n```";
  for (std::size_t at = md.find(open); at != std::string::npos; at = md.find(open, at)) {
    const std::size_t begin = at + open.size(), end = md.find(close, begin);
    ASSERT_NE(end, std::string::npos) << "unclosed ```json block";
    const std::size_t line = 1 + std::count(md.begin(), md.begin() + begin, '\n');
    examples.push_back(
        ParseDeploymentJson(md.substr(begin, end - begin), fmt::format("docs/format.md:{}", line)));
    at = end + close.size();
  }
  ASSERT_EQ(examples.size(), 1u);
  const Deployment& d = examples[0];
  EXPECT_EQ(d.agents.size(), 2u);
  EXPECT_EQ(d.agents[d.ego_index()].num_rows(), 10u);
  ASSERT_EQ(d.replans.size(), 1u);
  EXPECT_EQ(d.replans[0].num_candidates, 2);
  EXPECT_EQ(d.replans[0].horizon, 3);
  ASSERT_EQ(d.replans[0].predictions.size(), 1u);
  EXPECT_EQ(d.replans[0].predictions[0].num_modes, 2);
  EXPECT_TRUE(d.replans[0].predicted_rewards.has_value());
}

}  // namespace
}  // namespace hindsight

namespace hindsight {
namespace {

// Two entries for one agent in `states` must not silently keep the last one.
TEST(DeploymentJsonTest, RejectsDuplicateKeysInAnObject) {
  std::string text = WriteDeploymentJson(testing::SmallDeployment("dup"));
  const std::size_t states = text.find("\"states\":{");
  ASSERT_NE(states, std::string::npos);
  const std::size_t first = text.find('"', states + 10);  // the first agent id of states
  const std::size_t close = text.find('"', first + 1);
  const std::string id = text.substr(first, close - first + 1);
  text.insert(states + 10, id + ":[],");
  const std::string error = ParseError(text);
  EXPECT_THAT(error, HasSubstr("demo.json: scene \"dup\": duplicate key " + id));
}

}  // namespace
}  // namespace hindsight
