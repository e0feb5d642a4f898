#include "socialnav/study/deployments.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/real_data_dir.h"
#include "socialnav/study/test/temp_dir.h"
#include "socialnav/world/kinematics.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav::study {
namespace {

namespace fs = std::filesystem;
using ::hindsight::testing::ErrorOf;
using socialnav::HumanGoal;
using ::testing::HasSubstr;

// The first `lines` lines of the real data file `from` (relative to
// $HINDSIGHT_DATA_DIR, core/test/real_data_dir.h), written to `to`: tests cut their
// excerpts at run time and never copy the files. Only for tests that start with
// HINDSIGHT_SKIP_WITHOUT_REAL_DATA().
void CutExcerpt(const std::string& from, const fs::path& to, int lines) {
  const auto data = ::hindsight::testing::RealDataDir();
  ASSERT_TRUE(data.has_value()) << ::hindsight::testing::RealDataSkipMessage();
  std::ifstream in(*data / from);
  ASSERT_TRUE(in.good()) << from;
  fs::create_directories(to.parent_path());
  std::ofstream out(to);
  std::string line;
  for (int i = 0; i < lines && std::getline(in, line); ++i) out << line << '\n';
}

bool SamePoints(const std::vector<Point2>& a, const std::vector<Point2>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].x_m != b[i].x_m || a[i].y_m != b[i].y_m) return false;
  return true;
}

class DeploymentsTest : public testing::TempDirTest {
 protected:
  const socialnav::SocialNavRuleSampler planner_;
};

TEST(QualitativeCasesTest, TheCasesMeanWhatTheySayInTheConflictTable) {
  const socialnav::SocialNavWorld& world = StudyWorld();
  const socialnav::RuleBasedGenerator generator(world);
  const auto cases = QualitativeCases();
  ASSERT_EQ(cases.size(), 3u);
  // What the cue predicts: the most probable human goal of the generator's rule.
  auto predicted = [&](double cue) {
    return MostFrequentGoal(generator.HumanGoalProbabilitiesGiven(cue));
  };
  const QualitativeCase& nominal = cases[0];
  EXPECT_STREQ(nominal.name, "nominal");
  EXPECT_EQ(predicted(nominal.behaviour_cue), nominal.human_goal);  // correct prediction
  EXPECT_FALSE(world.Conflicts(nominal.human_goal, nominal.robot_goal));

  const QualitativeCase& harmless = cases[1];
  EXPECT_STREQ(harmless.name, "harmless-misprediction");
  EXPECT_EQ(predicted(harmless.behaviour_cue), HumanGoal::kLeft);
  EXPECT_EQ(harmless.human_goal, HumanGoal::kStraight);                      // a misprediction ...
  EXPECT_FALSE(world.Conflicts(HumanGoal::kLeft, harmless.robot_goal));      // ... that does not
  EXPECT_FALSE(world.Conflicts(HumanGoal::kStraight, harmless.robot_goal));  // matter

  const QualitativeCase& close = cases[2];
  EXPECT_STREQ(close.name, "close-proximity");
  EXPECT_EQ(predicted(close.behaviour_cue), HumanGoal::kStraight);
  EXPECT_EQ(close.human_goal, HumanGoal::kRight);
  EXPECT_FALSE(world.Conflicts(HumanGoal::kStraight, close.robot_goal));  // the robot keeps g^R
  EXPECT_TRUE(world.Conflicts(HumanGoal::kRight, close.robot_goal));      // and meets the human
}

TEST_F(DeploymentsTest, TheCasesDeployedWithTheRulePlannerComeOutAsNamed) {
  const std::vector<SocialNavDeployment> d =
      DeployAll(planner_, "socialnav-rules", CaseSetups(1), kPaperNumSamples, 1, nullptr);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].id, "case-nominal");
  for (const SocialNavDeployment& x : d) {
    EXPECT_EQ(ValidateDeployment(x), "");
    EXPECT_EQ(x.actual_human_goal, *x.intended_human_goal) << x.id;  // the controller got there
    EXPECT_EQ(StudyWorld().ClassifyRobotGoal(x.robot_headings_rad), 0) << x.id;
  }
  EXPECT_EQ(d[0].prediction.goal, HumanGoal::kStraight);
  EXPECT_EQ(d[1].prediction.goal, HumanGoal::kLeft);
  EXPECT_EQ(d[2].prediction.goal, HumanGoal::kStraight);
  EXPECT_FALSE(d[0].mispredicted);
  EXPECT_TRUE(d[1].mispredicted);
  EXPECT_TRUE(d[2].mispredicted);
  EXPECT_FALSE(d[0].close_proximity);
  EXPECT_FALSE(d[1].close_proximity);
  EXPECT_TRUE(d[2].close_proximity);
  EXPECT_LT(d[2].min_distance_m, 1.0);
}

TEST_F(DeploymentsTest, DeploymentsReplayFromTheStudySeedOnAnyThreadCount) {
  std::vector<DeploymentSetup> setups = CaseSetups(5);
  for (DeploymentSetup& s : RandomSetups(6, 5)) setups.push_back(std::move(s));
  const auto a = DeployAll(planner_, "socialnav-rules", setups, 40, 1, nullptr);
  const auto b = DeployAll(planner_, "socialnav-rules", setups, 40, 2, nullptr);
  const auto c = DeployAll(planner_, "socialnav-rules", CaseSetups(6), 40, 1, nullptr);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(DeploymentToJson(a[i]), DeploymentToJson(b[i]));
  EXPECT_NE(a[0].seed, c[0].seed);
  EXPECT_NE(a[0].human_headings_rad, c[0].human_headings_rad);
  EXPECT_EQ(a[0].sample_seed, SampleSeedOf(DeploymentSeed(5, DeploymentKind::kCase, 0)));
}

// What a resumed `socialnav simulate` keeps: a stored deployment of the same
// setup and number of samples, nothing else.
TEST_F(DeploymentsTest, ADeploymentIsRecognisedAsItsSetupsOnly) {
  const std::vector<DeploymentSetup> setups = RandomSetups(3, 5);
  const std::vector<SocialNavDeployment> d =
      DeployAll(planner_, "socialnav-rules", setups, 40, 1, nullptr);
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_TRUE(IsDeploymentOfSetup(d[i], setups[i], 40)) << i;
    EXPECT_FALSE(IsDeploymentOfSetup(d[i], setups[i], 41)) << i;  // other samples
    EXPECT_FALSE(IsDeploymentOfSetup(d[i], setups[(i + 1) % 3], 40)) << i;
  }
  // The same id from another study seed (another human).
  EXPECT_FALSE(IsDeploymentOfSetup(d[0], RandomSetups(1, 6)[0], 40));
  DeploymentSetup moved = setups[0];
  moved.human_positions_m.back().x_m += 1e-9;
  EXPECT_FALSE(IsDeploymentOfSetup(d[0], moved, 40));
}

TEST(RandomSetupsTest, DrawTheCueAndTheGoalAndTheHumanFromTheGenerator) {
  const std::vector<DeploymentSetup> a = RandomSetups(200, 3);
  EXPECT_EQ(a.size(), 200u);
  EXPECT_EQ(a[7].id, "random-0007");
  int goal1 = 0, off_cue = 0;
  const socialnav::RuleBasedGenerator generator(StudyWorld());
  for (const DeploymentSetup& s : a) {
    EXPECT_GE(s.context.behaviour_cue, 0.0);
    EXPECT_LT(s.context.behaviour_cue, 1.0);
    goal1 += s.context.robot_goal;
    ASSERT_TRUE(s.cue_noise.has_value());
    const HumanGoal cued =
        MostFrequentGoal(generator.HumanGoalProbabilitiesGiven(s.context.behaviour_cue));
    off_cue += *s.intended_human_goal != cued ? 1 : 0;
    EXPECT_TRUE(SamePoints(s.human_positions_m, StudyWorld().HumanPositions(s.human_headings_rad)));
  }
  EXPECT_GT(goal1, 70);  // uniform: 100 expected
  EXPECT_LT(goal1, 130);
  EXPECT_GT(off_cue, 5);  // the cue noise makes some humans go against their cue
  EXPECT_LT(off_cue, 60);
  // The rule decides g^R only; the rest is the same draw.
  const std::vector<DeploymentSetup> alternate = RandomSetups(4, 3, RobotGoalRule::kAlternate);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(alternate[i].context.robot_goal, i % 2);
    EXPECT_EQ(alternate[i].context.behaviour_cue, a[i].context.behaviour_cue);
  }
  EXPECT_TRUE(RandomSetups(0, 3).empty());
  EXPECT_THAT(ErrorOf([] { RandomSetups(-1, 3); }), HasSubstr("count = -1"));
}

TEST(RobotGoalRuleTest, NamesParse) {
  EXPECT_EQ(ParseRobotGoalRule("alternate"), RobotGoalRule::kAlternate);
  EXPECT_EQ(ParseRobotGoalRule("1"), RobotGoalRule::kGoal1);
  EXPECT_EQ(ToString(RobotGoalRule::kUniform), "uniform");
  EXPECT_THAT(ErrorOf([] { ParseRobotGoalRule("2"); }), HasSubstr("robot goal = \"2\""));
}

TEST_F(DeploymentsTest, ARealCitrTrackIsPlacedIntoTheSceneAndDeployed) {
  HINDSIGHT_SKIP_WITHOUT_REAL_DATA();
  // Two pedestrians of a CITR recording (206 frames each at 29.97 Hz).
  CutExcerpt("citr/vci_front/front_interaction_01_traj_ped_filtered.csv",
             dir_ / "citr" / "front_01_traj_ped_filtered.csv", 1 + 2 * 206);
  const std::vector<tracks::TrackFile> files = ResolveTrackInputs({dir_});
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].source, "citr");
  // The citr folder itself names its files the same way.
  const std::vector<tracks::TrackFile> from_citr = ResolveTrackInputs({dir_ / "citr"});
  ASSERT_EQ(from_citr.size(), 1u);
  EXPECT_EQ(from_citr[0].relative_path, files[0].relative_path);
  EXPECT_EQ(from_citr[0].source, "citr");
  const RealSetups real = MakeRealSetups(files, {}, 1);
  ASSERT_EQ(real.files.size(), 1u);
  EXPECT_EQ(real.files[0].tracks, 2);
  EXPECT_EQ(real.num_refused(), 0);
  ASSERT_GE(real.setups.size(), 1u);
  EXPECT_EQ(real.files[0].episodes, static_cast<int>(real.setups.size()));
  const DeploymentSetup& s = real.setups[0];
  EXPECT_THAT(s.id, ::testing::StartsWith("real/citr/front_01_traj_ped_filtered/1/"));
  EXPECT_EQ(s.context.robot_goal, 0);  // alternate: the first episode gets goal 0
  EXPECT_DOUBLE_EQ(s.context.behaviour_cue, StudyWorld().BehaviorCue(s.human_headings_rad));
  ASSERT_TRUE(s.track.has_value());
  EXPECT_EQ(s.track->recording, "citr_pedestrian");
  EXPECT_EQ(s.track->interpolation, "none");
  EXPECT_FALSE(s.track->interpolated);
  EXPECT_DOUBLE_EQ(s.track->recording_rate_hz, tracks::kCitrFrameRateHz);
  EXPECT_EQ(s.track->stationary.size(), 6u);
  EXPECT_FALSE(s.intended_human_goal.has_value());

  const SocialNavDeployment d = Deploy(planner_, "socialnav-rules", s, 60);
  EXPECT_EQ(ValidateDeployment(d), "");
  // The distance is measured to the real placed positions, not to a
  // constant-speed walker along the same headings.
  const auto robot = StudyWorld().RobotPositions(d.robot_headings_rad);
  EXPECT_DOUBLE_EQ(d.min_distance_m, socialnav::MinDistance(robot, s.human_positions_m));
  EXPECT_FALSE(SamePoints(s.human_positions_m, StudyWorld().HumanPositions(s.human_headings_rad)));
  // Seeds come from the id: the same episode alone gets the same seed.
  EXPECT_EQ(MakeRealSetups(files, {}, 1).setups[0].seed, s.seed);
  EXPECT_NE(MakeRealSetups(files, {}, 2).setups[0].seed, s.seed);
}

TEST_F(DeploymentsTest, EthUcyNeedsExplicitInterpolation) {
  HINDSIGHT_SKIP_WITHOUT_REAL_DATA();
  CutExcerpt("eth_ucy/biwi_hotel.txt", dir_ / "eth_ucy" / "hotel.txt", 1500);
  const std::vector<tracks::TrackFile> files = ResolveTrackInputs({dir_ / "eth_ucy" / "hotel.txt"});
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].kind, tracks::TrackFileKind::kEthUcy);
  EXPECT_EQ(files[0].source, "eth_ucy/hotel");
  // An eth_ucy folder given itself finds the same file, named as from its parent.
  const std::vector<tracks::TrackFile> from_folder = ResolveTrackInputs({dir_ / "eth_ucy"});
  ASSERT_EQ(from_folder.size(), 1u);
  EXPECT_EQ(from_folder[0].relative_path, "eth_ucy/hotel.txt");
  EXPECT_EQ(from_folder[0].source, "eth_ucy/hotel");
  const RealSetups refused = MakeRealSetups(files, {}, 1);
  EXPECT_EQ(refused.num_refused(), 1);
  EXPECT_THAT(refused.files[0].refused, HasSubstr("2.5 Hz"));
  EXPECT_TRUE(refused.setups.empty());

  RealTrackOptions linear;
  linear.path.upsampling = tracks::Interpolation::kLinear;
  const RealSetups real = MakeRealSetups(files, linear, 1);
  EXPECT_EQ(real.num_refused(), 0);
  ASSERT_FALSE(real.setups.empty());
  for (const DeploymentSetup& s : real.setups) {
    EXPECT_EQ(s.track->interpolation, "linear");
    EXPECT_TRUE(s.track->interpolated);
    EXPECT_DOUBLE_EQ(s.track->recording_rate_hz, 2.5);
  }
}

TEST_F(DeploymentsTest, TrackInputErrorsNameTheFile) {
  EXPECT_THROW(ResolveTrackInputs({dir_ / "missing.csv"}), IoError);
  fs::create_directories(dir_ / "empty");
  EXPECT_THAT(ErrorOf([&] { ResolveTrackInputs({dir_ / "empty"}); }),
              HasSubstr("empty: no pedestrian track files in this folder"));
  std::ofstream(dir_ / "x_traj_veh_filtered.csv") << "id,frame\n";
  EXPECT_THAT(ErrorOf([&] { ResolveTrackInputs({dir_ / "x_traj_veh_filtered.csv"}); }),
              HasSubstr("x_traj_veh_filtered.csv: not a pedestrian track file"));
  std::ofstream(dir_ / "bad_traj_ped_filtered.csv")
      << "id,frame,label,x_est,y_est,vx_est,vy_est\n1,1,ped,0,0,0,0\n1,2,ped,zero,0,0,0\n";
  const auto files = ResolveTrackInputs({dir_ / "bad_traj_ped_filtered.csv"});
  const std::string error = ErrorOf([&] { MakeRealSetups(files, {}, 1); });
  EXPECT_THAT(error, HasSubstr("bad_traj_ped_filtered.csv:3"));
  RealTrackOptions eight;
  eight.episode.num_actions = 8;
  EXPECT_THAT(eight.Validate(),
              HasSubstr("episode.num_actions = 8: must be the world's num_steps = 6"));
  EXPECT_EQ(RealTrackOptions{}.Validate(), "");
}

TEST(CountByGroupTest, CountsEachGroupByHand) {
  auto deployment = [](DeploymentKind kind, const char* source, bool mispredicted, bool close) {
    SocialNavDeployment d;
    d.kind = kind;
    if (source) {
      d.track.emplace();
      d.track->source = source;
    }
    d.mispredicted = mispredicted;
    d.close_proximity = close;
    return d;
  };
  const std::vector<SocialNavDeployment> ds = {
      deployment(DeploymentKind::kRandom, nullptr, true, false),
      deployment(DeploymentKind::kReal, "eth_ucy/biwi_hotel", false, true),
      deployment(DeploymentKind::kCase, nullptr, true, true),
      deployment(DeploymentKind::kRandom, nullptr, false, true),
      deployment(DeploymentKind::kReal, "citr/vci_front", true, false),
      deployment(DeploymentKind::kReal, "eth_ucy/biwi_hotel", true, true)};
  const std::vector<DeploymentCounts> g = CountByGroup(ds);
  ASSERT_EQ(g.size(), 4u);  // in name order
  EXPECT_EQ(g[0].group, "case");
  EXPECT_EQ(g[1].group, "random");
  EXPECT_EQ(g[2].group, "real:citr/vci_front");
  EXPECT_EQ(g[3].group, "real:eth_ucy/biwi_hotel");
  EXPECT_EQ(std::vector<int>({g[1].deployments, g[1].mispredicted, g[1].close_proximity}),
            std::vector<int>({2, 1, 1}));
  EXPECT_EQ(std::vector<int>({g[3].deployments, g[3].mispredicted, g[3].close_proximity}),
            std::vector<int>({2, 1, 2}));
  EXPECT_EQ(g[0].deployments + g[2].deployments, 2);
  EXPECT_TRUE(CountByGroup({}).empty());
}

}  // namespace
}  // namespace hindsight::socialnav::study
