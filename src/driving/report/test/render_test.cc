#include "driving/report/render.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>
#include <set>

#include "core/error.h"
#include "driving/example/example_dataset.h"
#include "driving/scoring/scene_grm.h"
#include "report/svg.h"
#include "report/test/xml_check.h"

namespace hindsight {
namespace {

using testing::CheckXml;
using ::testing::HasSubstr;
using ::testing::Not;

// Occurrences of `needle` in `haystack`.
int Count(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (std::size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + needle.size()))
    ++n;
  return n;
}

// A two-lane road along +x; the ego in the right lane (y = 0) at 10 m/s; a1
// stopped ahead in the ego's lane at x = 12; a2 in the left lane (y = 3.6)
// driving at 9 m/s. Replans at steps 0, 5 and 10, each with three H = 10
// candidates: keep 10 m/s (runs into a1), brake at 3 m/s², swerve left. The
// predictor gives a1 70 % for driving off (wrong) and 30 % for staying.
Deployment RoadScene() {
  Deployment d;
  d.scene = "road";
  d.dt_s = 0.1;
  d.reward = {"tpp", {}};
  d.map.lanes.push_back({"l0", {{-10, 0}, {100, 0}}, 3.6, "l1", {}, {}, {}});
  d.map.lanes.push_back({"l1", {{-10, 3.6}, {100, 3.6}}, 3.6, {}, "l0", {}, {}});
  Agent ego{"ego", "vehicle", {4.5, 1.9}, true, {}, {}};
  Agent a1{"a1", "vehicle", {4.5, 1.9}, false, {}, {}};
  Agent a2{"a2", "vehicle", {4.5, 1.9}, false, {}, {}};
  for (int s = 0; s < 40; ++s) {
    ego.rows.push_back({0.1 * s, 0, 0, 10}), ego.observed.push_back(1);
    a1.rows.push_back({12, 0, 0, 0}), a1.observed.push_back(1);
    a2.rows.push_back({5 + 0.9 * s, 3.6, 0, 9}), a2.observed.push_back(1);
  }
  d.agents = {ego, a1, a2};
  for (const int step : {0, 5, 10}) {
    const double x0 = 0.1 * step;
    Replan r;
    r.step = step;
    r.num_candidates = 3;
    r.horizon = 10;
    for (int h = 1; h <= 10; ++h) r.candidates.push_back({x0 + 1.0 * h, 0, 0, 10});
    for (int h = 1; h <= 10; ++h) r.candidates.push_back({x0 + 0.5 * h, 0, 0, 10 - 0.3 * h});
    for (int h = 1; h <= 10; ++h) r.candidates.push_back({x0 + 1.0 * h, 0.3 * h, 0.3, 10});
    r.executed = step == 10 ? 1 : 0;
    HumanPrediction p{1, 2, 10, {0.7, 0.3}, {}};
    for (int h = 1; h <= 10; ++h) p.modes.push_back({12.0 + 0.5 * h, 0});
    for (int h = 1; h <= 10; ++h) p.modes.push_back({12.0, 0});
    r.predictions.push_back(p);
    d.replans.push_back(r);
  }
  return d;
}

// --- options and small helpers ---------------------------------------------

TEST(RenderOptionsTest, DefaultsAreValidAndBadValuesNameThemselves) {
  EXPECT_EQ(RenderOptions{}.Validate(), "");
  RenderOptions o;
  o.view_radius_m = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("view_radius_m = 0"));
  o = RenderOptions{};
  o.pixels_per_m = 500;
  EXPECT_THAT(o.Validate(), HasSubstr("pixels_per_m = 500"));
  o = RenderOptions{};
  o.beta = -1;
  EXPECT_THAT(o.Validate(), HasSubstr("beta = -1"));
  o = RenderOptions{};
  o.strip_replans = 0;
  EXPECT_THAT(o.Validate(), HasSubstr("strip_replans = 0"));
  o = RenderOptions{};
  o.play_interval_ms = 5;
  EXPECT_THAT(o.Validate(), HasSubstr("play_interval_ms = 5"));
  EXPECT_THROW(RenderReplanSvg(RoadScene(), 0, o), InvalidInput);
}

TEST(ReplanLookupTest, FindsStepsAndTheNearestOnes) {
  const Deployment d = RoadScene();  // replans at steps 0, 5, 10
  EXPECT_EQ(FindReplanAtStep(d, 5), std::optional<std::size_t>(1));
  EXPECT_FALSE(FindReplanAtStep(d, 7).has_value());
  EXPECT_FALSE(FindReplanAtStep(d, -5).has_value());
  EXPECT_EQ(NearestReplanSteps(d, 7, 2), (std::vector<std::int64_t>{5, 10}));
  // 5 and 15 would tie around 10; here 0 and 10 tie around 5's neighbours.
  EXPECT_EQ(NearestReplanSteps(d, 5, 2), (std::vector<std::int64_t>{0, 5}));
  EXPECT_EQ(NearestReplanSteps(d, 1000, 5), (std::vector<std::int64_t>{0, 5, 10}));
  EXPECT_TRUE(NearestReplanSteps(d, 3, 0).empty());
}

// Hand-worked: candidate 0 of the first replan has the ego (4.5 x 1.9 m) at
// x = h + 1, y = 0 at row h; a1 (4.5 x 1.9 m) stands at x = 12 in the same
// lane. At the last row (x = 10) the boxes overlap by 12 - 10 - 4.5 = -2.5
// along x and by 0 - 1.9 = -1.9 across: the separating-axis gap is the larger,
// -1.9 (the smallest penetration). The braking candidate stays behind a1
// (x = 0.5 (h + 1)); its closest agent is a2 alongside in the left lane: the
// gap across is 3.6 - 1.9 = 1.7, along x 0.9 + 0.4 h, so 1.7 for h <= 2, and
// the earliest row wins.
TEST(ClosestApproachTest, HandWorkedGapsOnAStraightRoad) {
  const Deployment d = RoadScene();
  const ClosestApproach run_in = FindClosestApproach(d, d.replans[0], 0);
  EXPECT_EQ(run_in.agent, 1);
  EXPECT_EQ(run_in.row, 9);
  EXPECT_NEAR(run_in.gap_m, -1.9, 1e-12);
  const ClosestApproach brake = FindClosestApproach(d, d.replans[0], 1);
  EXPECT_EQ(brake.agent, 2);
  EXPECT_EQ(brake.row, 0);
  EXPECT_NEAR(brake.gap_m, 1.7, 1e-12);
  Deployment alone = d;
  alone.agents.resize(1);  // only the ego
  alone.replans[0].predictions.clear();
  EXPECT_EQ(FindClosestApproach(alone, alone.replans[0], 0).agent, -1);
}

TEST(DescribeReplanTest, CollectsRegretAdeAndApproaches) {
  const Deployment d = RoadScene();
  const auto replay = ReplayScene(d, ReplayOptions{});
  const ReplanFacts f = DescribeReplan(d, 0, replay[0]);
  EXPECT_EQ(f.replay.regret.executed, 0);
  EXPECT_EQ(f.replay.regret.best, 1);  // braking
  EXPECT_GT(f.replay.regret.grm, 0.0);
  ASSERT_EQ(f.humans.size(), 1u);
  // Most likely mode moves 0.5 m per step away: ADE = mean of 0.5 h, h = 1..10.
  ASSERT_TRUE(f.ade.has_value());
  EXPECT_NEAR(f.ade->ade_m, 2.75, 1e-12);
  EXPECT_NEAR(f.executed_approach.gap_m, -1.9, 1e-12);
  EXPECT_NEAR(f.best_approach.gap_m, 1.7, 1e-12);
  EXPECT_THROW(DescribeReplan(d, 3, replay[0]), InvalidInput);
}

// --- the view ----------------------------------------------------------------

TEST(FitViewTest, ContainsTheEgoCandidatesAndNearbyHumans) {
  const Deployment d = RoadScene();
  const RenderOptions o;
  const ViewRect v = FitView(d, 1, o);
  const Replan& r = d.replans[1];
  EXPECT_TRUE(v.Contains(d.agents[0].rows[r.step].position()));
  for (const State& s : r.candidates) EXPECT_TRUE(v.Contains(s.position()));
  EXPECT_TRUE(v.Contains(d.agents[1].rows[r.step].position()));
  EXPECT_TRUE(v.Contains(d.agents[2].rows[r.step + r.horizon].position()));
  // Minimum size: 820 px at 10 px/m is 82 m wide; 28 m high.
  EXPECT_NEAR(v.width_m, 82.0, 1e-9);
  EXPECT_NEAR(v.height_m, 28.0, 1e-9);
}

TEST(FitViewTest, KeepsToTheRadiusAroundTheEgo) {
  Deployment d = RoadScene();
  for (State& s : d.agents[2].rows) s.x_m += 5000;                               // a2 far ahead
  for (int h = 0; h < 10; ++h) d.replans[0].candidates[20 + h].y_m = 100.0 * h;  // wild candidate
  RenderOptions o;
  o.view_radius_m = 30;
  o.pixels_per_m = 30;  // minimum width 820 / 30 = 27.3 m: the radius decides
  const ViewRect v = FitView(d, 0, o);
  EXPECT_LE(v.y_min_m + v.height_m, 30.0 + 4.0 + 1e-9);  // clipped to ego ± radius, 4 m margin
  EXPECT_LE(v.x_min_m + v.width_m, 30.0 + 4.0 + 1e-9);
  EXPECT_FALSE(v.Contains(d.agents[2].rows[0].position()));
}

// --- one replan ------------------------------------------------------------

TEST(RenderReplanSvgTest, IsWellFormedSvgWithEveryLayer) {
  const Deployment d = RoadScene();
  const std::string svg = RenderReplanSvg(d, 0, RenderOptions{});
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "svg");
  EXPECT_THAT(svg, HasSubstr("xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_EQ(Count(svg, "class=\"ln\""), 2);      // two lane areas
  EXPECT_EQ(Count(svg, "class=\"cl\""), 2);      // and their centrelines
  EXPECT_EQ(Count(svg, "class=\"cd\""), 3);      // K candidates
  EXPECT_EQ(Count(svg, "class=\"ex\""), 2);      // executed, and its legend key
  EXPECT_EQ(Count(svg, "class=\"bs\""), 2);      // best (not the executed one), and its key
  EXPECT_EQ(Count(svg, "class=\"eg\""), 1);      // the ego box
  EXPECT_EQ(Count(svg, "class=\"ag\""), 2);      // two humans
  EXPECT_EQ(Count(svg, "class=\"pr\""), 2 + 1);  // a1's two modes, and the legend key
  EXPECT_EQ(Count(svg, "class=\"ob\""), 2 + 1);  // two observed futures, and the key
  EXPECT_EQ(Count(svg, "class=\"hz\""), 2);      // the humans at the end of the horizon
  // Executed (runs into a1) and best (passes a2 1.7 m apart) come within
  // 3 m of a human: the ego's and the human's box at that row, for each.
  EXPECT_EQ(Count(svg, "class=\"gh\""), 4);
  EXPECT_THAT(xml.text, HasSubstr("a1 · ADE 2.8 m"));
  EXPECT_THAT(xml.text, HasSubstr("\nego\n"));
  EXPECT_THAT(xml.text, HasSubstr("closest, executed: a1 gap -1.90 m at +1.0 s (overlap)"));
  EXPECT_THAT(xml.text, HasSubstr("ADE (most likely mode) 2.75 m, mean over 1 human"));
}

TEST(RenderReplanSvgTest, PanelShowsTheReplayNumbers) {
  const Deployment d = RoadScene();
  const ReplanReplay r = ReplayScene(d, ReplayOptions{})[1];
  const auto xml = CheckXml(RenderReplanSvg(d, 1, RenderOptions{}));
  ASSERT_TRUE(xml.ok()) << xml.error;
  const RegretResult& g = r.regret;
  EXPECT_THAT(xml.text, HasSubstr("road · step 5 · t = 0.50 s · replan 2 of 3"));
  EXPECT_THAT(xml.text, HasSubstr(fmt::format("GRM {:.3g}   RM {:.4g}", g.grm, g.rm)));
  EXPECT_THAT(xml.text, HasSubstr(fmt::format("r_exec {:<10} p_exec {:.3g}",
                                              fmt::format("{:.4g}", g.r_exec), g.p_exec)));
  EXPECT_THAT(xml.text, HasSubstr(fmt::format("r_best {:<10} p_best {:.3g}",
                                              fmt::format("{:.4g}", g.r_best), g.p_best)));
  EXPECT_THAT(xml.text, HasSubstr(fmt::format("best #{}, p {:.3g}", g.best, g.p_best)));
}

TEST(RenderReplanSvgTest, CandidatesAreColouredByTheirProbability) {
  const Deployment d = RoadScene();
  const ReplanReplay r = ReplayScene(d, ReplayOptions{})[0];
  const std::string svg = RenderReplanSvg(d, 0, RenderOptions{});
  for (int k = 0; k < 3; ++k) {
    const std::string hex = ProbabilityColor(r.probabilities[k] / r.regret.p_best).Hex();
    EXPECT_THAT(svg, HasSubstr("class=\"cd\" stroke=\"" + hex + "\"")) << k;
  }
  // The best candidate gets the darkest colour of the scale.
  EXPECT_THAT(svg, HasSubstr("class=\"cd\" stroke=\"#7a0010\""));
  // With beta = 0 every candidate is equally likely: all dark.
  RenderOptions flat;
  flat.beta = 0;
  EXPECT_EQ(Count(RenderReplanSvg(d, 0, flat), "class=\"cd\" stroke=\"#7a0010\""), 3);
}

TEST(RenderReplanSvgTest, ExecutedEqualToBestIsDashed) {
  const Deployment d = RoadScene();  // replan 2 executes the braking candidate, the best
  const std::string svg = RenderReplanSvg(d, 2, RenderOptions{});
  EXPECT_THAT(svg, HasSubstr("class=\"bs same\""));
  EXPECT_THAT(CheckXml(svg).text, HasSubstr("executed = best"));
  EXPECT_THAT(CheckXml(svg).text, HasSubstr("GRM 0   RM 0"));
}

// World +y is up: a2 (y = 3.6) is drawn above the ego (y = 0), i.e. at a
// smaller SVG y; and x grows to the right.
TEST(RenderReplanSvgTest, WorldYPointsUp) {
  const std::string svg = RenderReplanSvg(RoadScene(), 0, RenderOptions{});
  auto label_at = [&](const std::string& text) {
    const std::regex re("<text class=\"lb\"[^>]* x=\"([-0-9.]+)\" y=\"([-0-9.]+)\"[^>]*>" + text);
    std::smatch m;
    EXPECT_TRUE(std::regex_search(svg, m, re)) << text;
    return std::pair<double, double>(std::stod(m[1]), std::stod(m[2]));
  };
  const auto ego = label_at("ego"), a2 = label_at("a2"), a1 = label_at("a1");
  EXPECT_LT(a2.second, ego.second);
  EXPECT_GT(a1.first, ego.first);
  EXPECT_NEAR(a1.second, ego.second, 1e-9);           // same lane, same box
  EXPECT_NEAR(a1.first - ego.first, 12.0 * 10, 0.1);  // 12 m at 10 px/m
}

// a2 is moved alongside a1, one lane up: a1's label cannot go above its box
// (a2's box is there) and goes below it; labels take their agent's colour.
TEST(RenderReplanSvgTest, LabelsAvoidBoxesAndTakeTheAgentsColour) {
  Deployment d = RoadScene();
  for (State& s : d.agents[2].rows) s = {12, 3.0, 0, 0};
  const std::string svg = RenderReplanSvg(d, 0, RenderOptions{});
  const std::regex re(
      "<text class=\"lb\" style=\"fill:(#[0-9a-f]{6})\" x=\"([-0-9.]+)\" "
      "y=\"([-0-9.]+)\"[^>]*>(a[12])");
  std::map<std::string, std::pair<std::string, double>> labels;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it)
    labels[(*it)[4].str()] = {(*it)[1].str(), std::stod((*it)[3].str())};
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels["a1"].first, HumanColor(0).Darker().Hex());
  EXPECT_EQ(labels["a2"].first, HumanColor(1).Darker().Hex());
  // Pixel y of a1's centre: the view's top edge is y_max; 10 px/m.
  const ViewRect v = FitView(d, 0, RenderOptions{});
  const double a1_y_px = (v.y_min_m + v.height_m - 0.0) * 10;
  EXPECT_GT(labels["a1"].second, a1_y_px);             // below a1
  EXPECT_LT(labels["a2"].second, a1_y_px - 3.0 * 10);  // above a2
}

TEST(RenderReplanSvgTest, IsDeterministic) {
  const Deployment d = RoadScene();
  const Deployment copy = d;
  EXPECT_EQ(RenderReplanSvg(d, 1, RenderOptions{}), RenderReplanSvg(copy, 1, RenderOptions{}));
  EXPECT_EQ(RenderStripSvg(d, RenderOptions{}), RenderStripSvg(copy, RenderOptions{}));
  EXPECT_EQ(RenderSceneHtml(d, RenderOptions{}), RenderSceneHtml(copy, RenderOptions{}));
}

TEST(RenderReplanSvgTest, EscapesIdsInText) {
  Deployment d = RoadScene();
  d.scene = "a<b>&\"c\"";
  d.agents[1].id = "x&y";
  const std::string svg = RenderReplanSvg(d, 0, RenderOptions{});
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_THAT(svg, HasSubstr("a&lt;b&gt;&amp;&quot;c&quot;"));
  EXPECT_THAT(xml.text, HasSubstr("x&y · ADE"));
  EXPECT_THAT(svg, Not(HasSubstr("x&y")));
}

TEST(RenderReplanSvgTest, DegenerateScenesStillRender) {
  // No lanes, only the ego, one candidate, no predictions.
  Deployment d = RoadScene();
  d.map.lanes.clear();
  d.agents.resize(1);
  d.replans.resize(1);
  Replan& r = d.replans[0];
  r.predictions.clear();
  r.num_candidates = 1;
  r.candidates.resize(10);
  const std::string svg = RenderReplanSvg(d, 0, RenderOptions{});
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(Count(svg, "class=\"ln\""), 0);
  EXPECT_EQ(Count(svg, "class=\"bs same\""), 1);
  EXPECT_THAT(xml.text, HasSubstr("no human observed in the horizon"));
  EXPECT_THAT(xml.text, HasSubstr("ADE: no predicted human"));
  // A human observed only after the horizon, and a single-point lane.
  Deployment late = RoadScene();
  for (std::size_t s = 0; s < 20; ++s) late.agents[2].observed[s] = 0;
  late.map.lanes.push_back({"dot", {{3, -6}}, 2.0, {}, {}, {}, {}});
  const std::string svg2 = RenderReplanSvg(late, 0, RenderOptions{});
  EXPECT_TRUE(CheckXml(svg2).ok()) << CheckXml(svg2).error;
  EXPECT_EQ(Count(svg2, "class=\"ag\""), 1);  // a2 is not drawn
  EXPECT_THAT(svg2, HasSubstr("<circle class=\"ln\""));
  EXPECT_THROW(RenderReplanSvg(d, 1, RenderOptions{}), InvalidInput);
}

// Only the part of a long lane near the view is written: a 10 km lane of
// 10 001 points adds a few hundred bytes, not 100 KB.
TEST(RenderReplanSvgTest, LongLanesAreClippedToTheView) {
  Deployment d = RoadScene();
  const std::size_t base = RenderReplanSvg(d, 0, RenderOptions{}).size();
  Lane long_lane{"long", {}, 3.6, {}, {}, {}, {}};
  for (int i = 0; i <= 10000; ++i) long_lane.centerline.push_back({-5000.0 + i, -3.6});
  d.map.lanes.push_back(long_lane);
  const std::string svg = RenderReplanSvg(d, 0, RenderOptions{});
  EXPECT_TRUE(CheckXml(svg).ok());
  EXPECT_LT(svg.size() - base, 4000u);
}

TEST(RenderReplanSvgTest, UnregisteredRewardNamesTheOrigin) {
  Deployment d = RoadScene();
  d.reward.name = "mystery";
  try {
    RenderReplanSvg(d, 0, RenderOptions{}, "logs/x.json");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("logs/x.json: scene \"road\""));
  }
}

// --- strip and page ----------------------------------------------------------

TEST(RenderStripSvgTest, ShowsTheTopGrmReplansHighestFirst) {
  const Deployment d = RoadScene();
  const auto replay = ReplayScene(d, ReplayOptions{});
  const std::vector<std::size_t> top = TopGrmReplans(replay, 3);
  const std::string svg = RenderStripSvg(d, RenderOptions{});
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(Count(svg, "GRM rank "), 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string title =
        fmt::format("GRM rank {} · road · step {} ", i + 1, d.replans[top[i]].step);
    EXPECT_THAT(xml.text, HasSubstr(title));
  }
  EXPECT_LT(xml.text.find("GRM rank 1"), xml.text.find("GRM rank 2"));
  // Unique ids per frame.
  EXPECT_EQ(Count(svg, "id=\"r0c\""), 1);
  EXPECT_EQ(Count(svg, "id=\"r2c\""), 1);
  RenderOptions one;
  one.strip_replans = 1;
  EXPECT_EQ(Count(RenderStripSvg(d, one), "GRM rank "), 1);
  Deployment empty = d;
  empty.replans.clear();
  EXPECT_THROW(RenderStripSvg(empty, RenderOptions{}), InvalidInput);
}

TEST(RenderSceneHtmlTest, EveryReplanIsAFrameWithAChartPoint) {
  const Deployment d = RoadScene();
  const std::string html = RenderSceneHtml(d, RenderOptions{});
  const auto xml = CheckXml(html);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "html");
  EXPECT_EQ(Count(html, "<div class=\"frame\""), 3);
  EXPECT_EQ(Count(html, "data-frame=\""), 3);
  EXPECT_EQ(xml.elements.at("svg"), 1 + 3);  // the chart and the frames
  EXPECT_EQ(xml.elements.at("script"), 1);
  EXPECT_EQ(xml.elements.at("input"), 1);
  // Self-contained: no external scripts, styles, images or fonts.
  EXPECT_THAT(html, Not(HasSubstr("src=")));
  EXPECT_THAT(html, Not(HasSubstr("href")));
  EXPECT_THAT(html, Not(HasSubstr("@import")));
  EXPECT_EQ(Count(html, "http"), 4);  // the SVG namespace of the 4 <svg> elements
  // Opens at the highest-GRM replan unless told otherwise.
  const auto replay = ReplayScene(d, ReplayOptions{});
  const std::size_t top = TopGrmReplans(replay, 1)[0];
  EXPECT_THAT(html, HasSubstr(fmt::format("show({});", top)));
  EXPECT_THAT(RenderSceneHtml(d, RenderOptions{}, "", 2), HasSubstr("show(2);"));
  EXPECT_EQ(Count(RenderSceneHtml(d, RenderOptions{}, "", 2), "style=\"display:block\""), 1);
  EXPECT_THROW(RenderSceneHtml(d, RenderOptions{}, "", 3), InvalidInput);
}

// Every frame of a page has the same size (so the page does not jump while
// it plays).
TEST(RenderSceneHtmlTest, FramesShareOneSize) {
  const std::string html = RenderSceneHtml(RoadScene(), RenderOptions{});
  const std::regex re(
      "<div class=\"frame\"[^>]*>\n<svg [^>]*width=\"([0-9.]+)\" height=\"([0-9.]+)\"");
  std::set<std::string> sizes;
  int frames = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
       ++it, ++frames)
    sizes.insert((*it)[1].str() + "x" + (*it)[2].str());
  EXPECT_EQ(frames, 3);
  EXPECT_EQ(sizes.size(), 1u);
}

// The built-in example: a real candidate set (K = 25, H = 30, 6 humans).
TEST(RenderExampleTest, HighRegretExampleStepIsSmallAndComplete) {
  const Deployment d = MakeExampleScene(ExampleOptions{}, 2);  // cut-in-0002
  const auto replay = ReplayScene(d, ReplayOptions{});
  const std::size_t top = TopGrmReplans(replay, 1)[0];
  EXPECT_GT(replay[top].regret.grm, 0.05);
  const std::string svg = RenderReplanSvg(d, top, RenderOptions{});
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(Count(svg, "class=\"cd\""), 25);
  EXPECT_GE(Count(svg, "class=\"ag\""), 1);
  EXPECT_LT(svg.size(), 60u * 1024);
  const std::string html = RenderSceneHtml(d, RenderOptions{});
  ASSERT_TRUE(CheckXml(html).ok()) << CheckXml(html).error;
  EXPECT_EQ(Count(html, "<div class=\"frame\""), static_cast<int>(d.replans.size()));
  EXPECT_LT(html.size(), 1536u * 1024);
}

}  // namespace
}  // namespace hindsight
