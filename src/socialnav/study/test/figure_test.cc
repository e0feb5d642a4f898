#include "socialnav/study/figure.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"
#include "core/test/error_of.h"
#include "report/test/xml_check.h"
#include "socialnav/study/deployments.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav::study {
namespace {

using ::hindsight::testing::CheckXml;
using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;

// How often `needle` occurs in `text`.
int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = 0; (at = text.find(needle, at)) != std::string::npos; at += needle.size())
    ++n;
  return n;
}

// The three qualitative cases (40 samples each) deployed and scored with the
// rule-based planner.
class SocialNavFigureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const socialnav::SocialNavRuleSampler planner;
    deployments_ =
        new std::vector<socialnav::study::SocialNavDeployment>(socialnav::study::DeployAll(
            planner, "socialnav-rules", socialnav::study::CaseSetups(1), 40, 1, nullptr));
    scores_ = new std::vector<socialnav::study::DeploymentScore>();
    for (const auto& d : *deployments_)
      scores_->push_back(socialnav::study::ScoreDeployment(d, planner, {}));
  }
  static void TearDownTestSuite() {
    delete deployments_;
    delete scores_;
  }
  static std::vector<SocialNavPanel> Panels(std::vector<int> which) {
    std::vector<SocialNavPanel> panels;
    for (const int i : which) panels.push_back({&(*deployments_)[i], &(*scores_)[i], false});
    return panels;
  }
  static std::vector<socialnav::study::SocialNavDeployment>* deployments_;
  static std::vector<socialnav::study::DeploymentScore>* scores_;
};
std::vector<socialnav::study::SocialNavDeployment>* SocialNavFigureTest::deployments_ = nullptr;
std::vector<socialnav::study::DeploymentScore>* SocialNavFigureTest::scores_ = nullptr;

TEST_F(SocialNavFigureTest, OnePanelIsWellFormedAndShowsEverything) {
  const std::string svg = RenderSocialNavSvg(Panels({2}));
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(xml.root, "svg");
  EXPECT_EQ(Count(svg, "class=\"panel\""), 1);
  // 40 samples: a robot and a human path each, coloured by the human goal.
  EXPECT_EQ(Count(svg, "class=\"sample-robot goal-"), 40);
  EXPECT_EQ(Count(svg, "class=\"sample-human goal-"), 40);
  EXPECT_EQ(Count(svg, "class=\"executed-robot\""), 1);
  EXPECT_EQ(Count(svg, "class=\"observed-human\""), 1);
  EXPECT_EQ(Count(svg, "class=\"robot-step\""), 7);  // positions at t = 0..6
  EXPECT_EQ(Count(svg, "class=\"human-step\""), 7);
  EXPECT_EQ(Count(svg, "class=\"human-goal\""), 3);
  EXPECT_EQ(Count(svg, "class=\"robot-goal primary\""), 1);
  EXPECT_EQ(Count(svg, "class=\"robot-goal backup\""), 1);
  EXPECT_EQ(Count(svg, "class=\"grm-bar"), 6);
  // The close-proximity case: marked, and named in the title.
  EXPECT_EQ(Count(svg, "class=\"close-proximity\""), 1);
  EXPECT_EQ(Count(svg, "class=\"proximity-ring\""), 1);
  EXPECT_THAT(xml.text, HasSubstr("case: close-proximity"));
  EXPECT_THAT(xml.text, HasSubstr("predicted straight"));
  EXPECT_THAT(xml.text, HasSubstr("actual right"));
  EXPECT_THAT(xml.text, HasSubstr("(close proximity)"));
  EXPECT_THAT(xml.text, HasSubstr(fmt::format("GRM avg {:.3f}", (*scores_)[2].regret.avg)));
  EXPECT_THAT(xml.text, HasSubstr(fmt::format("{:.2f} m", (*deployments_)[2].min_distance_m)));
  EXPECT_THAT(xml.text, HasSubstr("in the planner's support"));
}

TEST_F(SocialNavFigureTest, PanelsSitSideBySideAndTheBytesAreDeterministic) {
  const std::string svg = RenderSocialNavSvg(Panels({0, 1, 2}));
  ASSERT_TRUE(CheckXml(svg).ok());
  EXPECT_EQ(Count(svg, "class=\"panel\""), 3);
  EXPECT_EQ(Count(svg, "id=\"scene-clip-2\""), 1);
  EXPECT_EQ(Count(svg, "class=\"close-proximity\""), 1);  // only the third case
  EXPECT_EQ(Count(svg, "class=\"closest-approach\""), 2);
  EXPECT_EQ(svg, RenderSocialNavSvg(Panels({0, 1, 2})));
  SocialNavFigureOptions few;
  few.max_samples_drawn = 5;
  EXPECT_EQ(Count(RenderSocialNavSvg(Panels({0}), few), "class=\"sample-robot"), 5);
}

TEST_F(SocialNavFigureTest, OutOfSupportStepsAreHatchedAndFlaggedInTheTitle) {
  socialnav::study::DeploymentScore score = (*scores_)[0];
  score.regret.steps[4].out_of_support = true;
  score.regret.num_out_of_support = 1;
  const SocialNavPanel panel{&(*deployments_)[0], &score, false};
  const std::string svg = RenderSocialNavSvg({&panel, 1});
  const auto xml = CheckXml(svg);
  ASSERT_TRUE(xml.ok()) << xml.error;
  EXPECT_EQ(Count(svg, "class=\"grm-bar out-of-support\""), 1);
  EXPECT_EQ(Count(svg, "url(#oos-hatch)"), 1);
  EXPECT_THAT(xml.text, HasSubstr("OUT OF SUPPORT (1 of 6 steps)"));
}

TEST_F(SocialNavFigureTest, BadInputsAreRefused) {
  EXPECT_THAT(ErrorOf([] { RenderSocialNavSvg({}); }), HasSubstr("no panels"));
  const SocialNavPanel empty{};
  EXPECT_THAT(ErrorOf([&] { RenderSocialNavSvg({&empty, 1}); }), HasSubstr("panels[0]"));
  SocialNavFigureOptions o;
  o.pixels_per_m = 5;
  EXPECT_EQ(o.Validate(), "pixels_per_m = 5: must be in [10, 200]");
  EXPECT_EQ(SocialNavFigureOptions{}.Validate(), "");
  EXPECT_THAT(ErrorOf([&] { RenderSocialNavSvg(Panels({0}), o); }), HasSubstr("pixels_per_m"));
}

}  // namespace
}  // namespace hindsight::socialnav::study
