// End-to-end tests of `hindsight render`: each test runs the real binary
// (HINDSIGHT_CLI) in a fresh temporary directory and checks its exit code,
// standard error and the SVG / HTML it writes. The example store is made once
// for the whole suite.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"
#include "report/test/xml_check.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using ::testing::HasSubstr;
using ::testing::Not;

int Count(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + needle.size()))
    ++n;
  return n;
}

class RenderCliTest : public CliFixture {
 protected:
  // Three example scenes: cruise-0000, braking-lead-0001, cut-in-0002.
  static void SetUpTestSuite() {
    store_dir_ = new fs::path(fs::temp_directory_path() /
                              ("hindsight_render_cli_test-" + std::to_string(getpid())));
    fs::remove_all(*store_dir_);
    fs::create_directories(*store_dir_);
    const RunResult r = RunIn(*store_dir_, {"example", "--out", "demo.db", "--scenes", "3"});
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    const RunResult s = RunIn(*store_dir_, {"score", "demo.db", "--quiet", "--steps", "steps.csv"});
    ASSERT_EQ(s.exit_code, kOk) << s.err;
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*store_dir_, ignored);
    delete store_dir_;
  }

  std::string Store() const { return (*store_dir_ / "demo.db").string(); }

  // The step and GRM (as the score table writes it) of the highest-GRM replan
  // of `scene`, from `score --steps`.
  static std::pair<std::string, double> HighestGrmStep(const std::string& scene) {
    std::istringstream in(ReadFile(*store_dir_ / "steps.csv"));
    std::string line;
    std::vector<std::string> header;
    std::pair<std::string, double> best{"", -1.0};
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      const std::vector<std::string> f = Split(line, ',');
      if (header.empty()) {
        header = f;
        continue;
      }
      const auto col = [&](const std::string& name) {
        return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) -
                                        header.begin());
      };
      if (f[col("scene")] != scene) continue;
      const double grm = std::stod(f[col("grm")]);
      if (grm > best.second) best = {f[col("step")], grm};
    }
    return best;
  }

  static fs::path* store_dir_;
};
fs::path* RenderCliTest::store_dir_ = nullptr;

TEST_F(RenderCliTest, StepSvgShowsTheScoredRegret) {
  const auto [step, grm] = HighestGrmStep("cut-in-0002");
  ASSERT_FALSE(step.empty());
  const RunResult r =
      RunOk({"render", Store(), "--scene", "cut-in-0002", "--step", step, "--out", "step.svg"});
  EXPECT_THAT(r.err, HasSubstr("render: wrote step.svg (step " + step + " of scene cut-in-0002, "));
  EXPECT_EQ(r.out, "");
  const std::string svg = ReadFile(Path("step.svg"));
  const auto xml = testing::CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "svg");
  EXPECT_THAT(xml.text, HasSubstr("cut-in-0002 · step " + step + " · "));
  // The picture's GRM is the one `score` reports for that replan.
  char expected[32];
  std::snprintf(expected, sizeof expected, "GRM %.3g ", grm);
  EXPECT_THAT(xml.text, HasSubstr(expected));
  EXPECT_EQ(Count(svg, "class=\"cd\""), 25);  // K candidates of the example
}

TEST_F(RenderCliTest, SvgWithoutStepIsAStripOfTheTopGrmReplans) {
  RunOk({"render", Store(), "--scene", "braking-lead-0001", "--out", "strip.svg"});
  const std::string svg = ReadFile(Path("strip.svg"));
  ASSERT_TRUE(testing::CheckXml(svg).ok()) << testing::CheckXml(svg).error;
  EXPECT_EQ(Count(svg, "GRM rank "), 3);
  RunOk({"render", Store(), "--scene", "braking-lead-0001", "--top", "2", "--out", "two.svg"});
  EXPECT_EQ(Count(ReadFile(Path("two.svg")), "GRM rank "), 2);
}

TEST_F(RenderCliTest, HtmlAnimatesEveryReplanAndOpensAtTheStep) {
  const RunResult r =
      RunOk({"render", Store(), "--scene", "cut-in-0002", "--step", "50", "--out", "scene.html"});
  EXPECT_THAT(r.err, HasSubstr("(21 replans of scene cut-in-0002, "));
  const std::string html = ReadFile(Path("scene.html"));
  ASSERT_TRUE(testing::CheckXml(html).ok()) << testing::CheckXml(html).error;
  EXPECT_EQ(Count(html, "<div class=\"frame\""), 21);
  EXPECT_THAT(html, HasSubstr("show(10);"));  // step 50 is replan 10 (every 5 steps)
  EXPECT_THAT(html, Not(HasSubstr("src=")));
}

TEST_F(RenderCliTest, RendersTheMinimalJsonScene) {
  const std::string json = SourcePath("docs/examples/minimal_scene.json");
  RunOk({"render", json, "--scene", "minimal-0001", "--step", "15", "--out", "m.svg"});
  const auto xml = testing::CheckXml(ReadFile(Path("m.svg")));
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_THAT(xml.text, HasSubstr("minimal-0001 · step 15 · t = 1.50 s · replan 2 of 2"));
  RunOk({"render", json, "--scene", "minimal-0001", "--out", "m.html"});
  EXPECT_EQ(Count(ReadFile(Path("m.html")), "<div class=\"frame\""), 2);
}

TEST_F(RenderCliTest, OutputIsByteIdenticalAcrossRuns) {
  for (const char* out : {"a.svg", "b.svg", "a.html", "b.html"})
    RunOk({"render", Store(), "--scene", "cruise-0000", "--out", out});
  EXPECT_EQ(ReadFile(Path("a.svg")), ReadFile(Path("b.svg")));
  EXPECT_EQ(ReadFile(Path("a.html")), ReadFile(Path("b.html")));
}

TEST_F(RenderCliTest, UnknownSceneListsKnownIds) {
  const RunResult r = Run({"render", Store(), "--scene", "cut-in-9", "--out", "x.svg"});
  ExpectOneLineError(r, kInvalidInput,
                     {"no scene \"cut-in-9\"", "known: \"cut-in-0002\", ", "(3 scenes)"});
  EXPECT_FALSE(fs::exists(Path("x.svg")));
  const std::string json = SourcePath("docs/examples/minimal_scene.json");
  ExpectOneLineError(Run({"render", json, "--scene", "nope", "--out", "x.svg"}), kInvalidInput,
                     {"no scene \"nope\"", "known: \"minimal-0001\" (1 scene)"});
}

TEST_F(RenderCliTest, StepThatIsNotAReplanListsTheNearest) {
  const RunResult r =
      Run({"render", Store(), "--scene", "cruise-0000", "--step", "7", "--out", "x.svg"});
  ExpectOneLineError(r, kInvalidInput,
                     {"--step 7 is not a replan step", "nearest replan steps: 0, 5, 10, 15",
                      "(21 replans, steps 0..100)"});
  ExpectOneLineError(
      Run({"render", Store(), "--scene", "cruise-0000", "--step", "-3", "--out", "x.svg"}),
      kInvalidInput, {"--step -3 is not a replan step"});
}

TEST_F(RenderCliTest, BadOptionsAreUsageErrorsCheckedFirst) {
  ExpectOneLineError(Run({"render", "missing.db", "--scene", "s", "--out", "x.png"}), kUsageError,
                     {"--out x.png: must end in .svg or .html"});
  ExpectOneLineError(
      Run({"render", "missing.db", "--scene", "s", "--beta", "-1", "--out", "x.svg"}), kUsageError,
      {"render: --beta -1: must be finite and >= 0"});
  ExpectOneLineError(
      Run({"render", "missing.db", "--scene", "s", "--radius", "0", "--out", "x.svg"}), kUsageError,
      {"render: --radius 0: must be > 0"});
  ExpectOneLineError(Run({"render", Store(), "--out", "x.svg"}), kUsageError, {"--scene"});
  ExpectOneLineError(Run({"render", Store(), "--scene", "cruise-0000"}), kUsageError, {"--out"});
}

TEST_F(RenderCliTest, MissingInputIsAnIoError) {
  ExpectOneLineError(Run({"render", "missing.db", "--scene", "s", "--out", "x.svg"}), kIoError,
                     {"missing.db"});
}

}  // namespace
}  // namespace hindsight
