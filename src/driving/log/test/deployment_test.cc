#include "driving/log/deployment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "core/error.h"
#include "driving/log/test/small_deployment.h"

namespace hindsight {
namespace {

using ::testing::HasSubstr;
using testing::SmallDeployment;

// The message ValidateDeployment throws for `d`, or "" when it is valid.
std::string ValidationError(const Deployment& d) {
  try {
    ValidateDeployment(d, "demo.json");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(DeploymentTest, FindsEgoAndAgents) {
  const Deployment d = SmallDeployment();
  EXPECT_EQ(d.ego_index(), 0);
  EXPECT_EQ(d.FindAgent("a2"), 2);
  EXPECT_EQ(d.FindAgent("nobody"), -1);
  EXPECT_EQ(Deployment{}.ego_index(), -1);
}

TEST(DeploymentTest, EqualityComparesEveryValue) {
  Deployment a = SmallDeployment(), b = SmallDeployment();
  EXPECT_EQ(a, b);
  b.replans[1].candidates[7].speed_mps += 1e-12;
  EXPECT_NE(a, b);
}

TEST(FieldErrorMessageTest, HasHouseShape) {
  EXPECT_EQ(FieldErrorMessage("demo.json", "truck-0007", "replans[3].executed", "120",
                              "must be in [0, 100)"),
            "demo.json: scene \"truck-0007\": replans[3].executed = 120: must be in [0, 100)");
  EXPECT_EQ(FieldErrorMessage("demo.jsonl:4", "", "format", "\"x\"", "must be y"),
            "demo.jsonl:4: format = \"x\": must be y");
}

TEST(ValidateDeploymentTest, AcceptsTheSmallScene) {
  EXPECT_EQ(ValidationError(SmallDeployment()), "");
}

TEST(ValidateDeploymentTest, AcceptsDegenerateButValidScenes) {
  Deployment d = SmallDeployment();
  d.map.lanes.clear();       // no lanes
  d.agents[2].rows.clear();  // an agent with no rows at all
  d.agents[2].observed.clear();
  d.agents[1].rows.resize(3);  // never observed after the first replan
  d.agents[1].observed.resize(3);
  d.replans[0].predictions.clear();        // no predictions
  d.replans[0].predicted_rewards.reset();  // no predicted rewards
  d.replans[1].step = 19;                  // horizon runs past the end of the log
  EXPECT_EQ(ValidationError(d), "");
  d.replans.clear();  // no replans at all
  EXPECT_EQ(ValidationError(d), "");
}

struct BrokenCase {
  const char* name;
  std::function<void(Deployment&)> mutate;
  std::vector<const char*> expected;  // substrings of the message
};

class ValidateDeploymentRejects : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(ValidateDeploymentRejects, WithOneClearLine) {
  Deployment d = SmallDeployment("truck-0007");
  GetParam().mutate(d);
  const std::string message = ValidationError(d);
  ASSERT_NE(message, "") << "accepted";
  EXPECT_THAT(message, HasSubstr("demo.json: scene \"truck-0007\": "));
  for (const char* s : GetParam().expected) EXPECT_THAT(message, HasSubstr(s));
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

constexpr double kInf = std::numeric_limits<double>::infinity();

INSTANTIATE_TEST_SUITE_P(
    Rules, ValidateDeploymentRejects,
    ::testing::Values(
        // Fuzz finding (issue 14): a store's text is any bytes; nlohmann then
        // threw type_error.316 on export.
        BrokenCase{"AgentIdNotUtf8",
                   [](Deployment& d) { d.agents[1].id = "a\xff"; },
                   {"agents[1].id = <bytes that are not UTF-8>: must be UTF-8 text"}},
        BrokenCase{"ProvenanceNotUtf8",
                   [](Deployment& d) { d.provenance.emplace_back("tool", "\xc3"); },
                   {"provenance.tool = <bytes that are not UTF-8>"}},
        // Fuzz finding (issue 14): a key of the log in a field path broke
        // the message over two lines.
        BrokenCase{
            "ParameterNameWithALineBreak",
            [](Deployment& d) { d.reward.params.emplace_back("w_c\nx", 1e9); },
            {"reward.params (name ", ") = \"w_c\\nx\": must not contain control characters"}},
        BrokenCase{"ExecutedOutOfRange",
                   [](Deployment& d) { d.replans[1].executed = 120; },
                   {"replans[1].executed = 120: must be in [0, 3) (the number of candidates)"}},
        BrokenCase{"NegativeExecuted",
                   [](Deployment& d) { d.replans[0].executed = -1; },
                   {"replans[0].executed = -1"}},
        BrokenCase{"StepPastTheLog",
                   [](Deployment& d) { d.replans[1].step = 20; },
                   {"replans[1].step = 20: must be < 20"}},
        BrokenCase{"NegativeStep",
                   [](Deployment& d) { d.replans[0].step = -2; },
                   {"replans[0].step = -2: must be >= 0"}},
        BrokenCase{"NullEgoRowAtReplan",
                   [](Deployment& d) { d.agents[0].observed[10] = 0; },
                   {"states.ego[10] = null", "replans[1].step = 10"}},
        BrokenCase{"NoEgo",
                   [](Deployment& d) { d.agents[0].is_ego = false; },
                   {"true for 0 agents", "exactly one"}},
        BrokenCase{
            "TwoEgos", [](Deployment& d) { d.agents[1].is_ego = true; }, {"true for 2 agents"}},
        BrokenCase{"DuplicateAgentIds",
                   [](Deployment& d) { d.agents[2].id = "a1"; },
                   {"agents[2].id = \"a1\": duplicate agent id"}},
        BrokenCase{"ZeroDt", [](Deployment& d) { d.dt_s = 0; }, {"dt_s = 0: must be > 0"}},
        BrokenCase{"NegativeDt", [](Deployment& d) { d.dt_s = -0.1; }, {"dt_s = -0.1"}},
        BrokenCase{"ZeroAgentLength",
                   [](Deployment& d) { d.agents[1].size.length_m = 0; },
                   {"agents[1].length_m = 0: must be > 0"}},
        BrokenCase{"NegativeAgentWidth",
                   [](Deployment& d) { d.agents[2].size.width_m = -1; },
                   {"agents[2].width_m = -1"}},
        BrokenCase{"ZeroLaneWidth",
                   [](Deployment& d) { d.map.lanes[1].width_m = 0; },
                   {"map.lanes[1].width_m = 0: must be > 0"}},
        BrokenCase{"UnknownLeftLane",
                   [](Deployment& d) { d.map.lanes[0].left = "l9"; },
                   {"map.lanes[0].left = \"l9\": no lane with this id"}},
        BrokenCase{"UnknownRightLane",
                   [](Deployment& d) { d.map.lanes[1].right = "l7"; },
                   {"map.lanes[1].right = \"l7\""}},
        BrokenCase{"UnknownSuccessor",
                   [](Deployment& d) { d.map.lanes[0].successors.push_back("l4"); },
                   {"map.lanes[0].successors[1] = \"l4\""}},
        BrokenCase{"DuplicateLaneIds",
                   [](Deployment& d) { d.map.lanes[1].id = "l0"; },
                   {"map.lanes[1].id = \"l0\": duplicate lane id"}},
        BrokenCase{"EmptyCenterline",
                   [](Deployment& d) { d.map.lanes[0].centerline.clear(); },
                   {"map.lanes[0].centerline"}},
        BrokenCase{"InfiniteState",
                   [](Deployment& d) { d.agents[1].rows[4].x_m = kInf; },
                   {"states.a1[4] = [inf, ", "finite"}},
        BrokenCase{"NanCandidate",
                   [](Deployment& d) { d.replans[0].candidates[6].y_m = std::nan(""); },
                   {"replans[0].candidates[1][1]", "finite"}},
        BrokenCase{"PredictionForEgo",
                   [](Deployment& d) { d.replans[0].predictions[0].agent = 0; },
                   {"replans[0].predictions.ego", "the ego has no predictions"}},
        BrokenCase{"PredictionForUnknownAgent",
                   [](Deployment& d) { d.replans[0].predictions[0].agent = 9; },
                   {"replans[0].predictions = agent index 9"}},
        BrokenCase{"ProbsCountNotModesCount",
                   [](Deployment& d) { d.replans[1].predictions[0].probs.push_back(0.1); },
                   {"replans[1].predictions.a1.probs = 3 values", "one probability per mode"}},
        BrokenCase{"ModeHorizonNotCandidateHorizon",
                   [](Deployment& d) {
                     auto& p = d.replans[1].predictions[0];
                     p.horizon = 4;
                     p.modes.resize(8);
                   },
                   {"replans[1].predictions.a1.modes[0] = 4 rows", "H = 5"}},
        BrokenCase{"NegativeProbability",
                   [](Deployment& d) { d.replans[0].predictions[0].probs[1] = -0.3; },
                   {"replans[0].predictions.a1.probs[1] = -0.3: must be >= 0"}},
        BrokenCase{"RaggedCandidates",
                   [](Deployment& d) { d.replans[0].candidates.pop_back(); },
                   {"replans[0].candidates = 14 rows", "3 x 5"}},
        BrokenCase{"NoCandidates",
                   [](Deployment& d) {
                     d.replans[0].num_candidates = 0;
                     d.replans[0].candidates.clear();
                   },
                   {"at least 1 candidate"}},
        BrokenCase{"MaskSizeMismatch",
                   [](Deployment& d) { d.agents[2].observed.pop_back(); },
                   {"states.a2 = 20 rows, 19 mask entries"}},
        BrokenCase{"InfinitePredictedReward",
                   [](Deployment& d) { (*d.replans[0].predicted_rewards)[2] = -kInf; },
                   {"replans[0].predicted_rewards[2] = -inf"}},
        BrokenCase{"NanRewardParam",
                   [](Deployment& d) { d.reward.params[1].second = std::nan(""); },
                   {"reward.params.w_lane = nan"}},
        BrokenCase{
            "EmptyRewardName", [](Deployment& d) { d.reward.name.clear(); }, {"reward.name"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(IsUtf8Test, AcceptsWellFormedTextOnly) {
  for (const char* good : {"", "abc", "caf\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x9a\x97",
                           "\xef\xbf\xbf", "\xf4\x8f\xbf\xbf"})
    EXPECT_TRUE(IsUtf8(good)) << good;
  for (const char* bad :
       {"\xff", "\x80", "caf\xc3", "\xc0\xaf" /* overlong '/' */, "\xe0\x80\xaf" /* overlong */,
        "\xed\xa0\x80" /* surrogate */, "\xf4\x90\x80\x80" /* above U+10FFFF */, "\xe2\x82"})
    EXPECT_FALSE(IsUtf8(bad)) << bad;
}

TEST(ValidateDeploymentTest, EmptySceneIdIsNamedWithoutScenePrefix) {
  Deployment d = SmallDeployment();
  d.scene.clear();
  EXPECT_EQ(ValidationError(d), "demo.json: scene = \"\": must be a non-empty string");
}

}  // namespace
}  // namespace hindsight
