#include "socialnav/study/deployments.h"

#include <fmt/format.h>

#include <array>
#include <map>
#include <system_error>

#include "core/error.h"
#include "core/parallel.h"
#include "core/random.h"
#include "socialnav/study/hash.h"
#include "socialnav/study/names.h"
#include "socialnav/world/kinematics.h"
#include "socialnav/world/real_tracks.h"
#include "socialnav/world/rule_based.h"
#include "tracks/resample.h"

namespace hindsight::socialnav::study {
namespace {

using socialnav::HumanGoal;
using socialnav::SocialNavWorld;

constexpr std::array<QualitativeCase, 3> kCases{{
    {"nominal", 0.5, 0, HumanGoal::kStraight,
     "cue straight, the human walks straight: a correct prediction"},
    {"harmless-misprediction", 0.15, 0, HumanGoal::kStraight,
     "cue left, the human walks straight: goal 0 was clear either way"},
    {"close-proximity", 0.5, 0, HumanGoal::kRight,
     "cue straight, the human turns right into the robot's path to goal 0"},
}};

constexpr internal::NameTable<RobotGoalRule, 4> kGoalRuleNames{
    {{RobotGoalRule::kGoal0, "0"},
     {RobotGoalRule::kGoal1, "1"},
     {RobotGoalRule::kAlternate, "alternate"},
     {RobotGoalRule::kUniform, "uniform"}}};

// The seed stream of a kind: 1 cases, 2 random, 3 real.
std::uint64_t StreamOf(DeploymentKind kind) {
  static_assert(static_cast<int>(DeploymentKind::kCase) == 0 &&
                static_cast<int>(DeploymentKind::kRandom) == 1 &&
                static_cast<int>(DeploymentKind::kReal) == 2);
  return 1 + static_cast<std::uint64_t>(kind);
}

std::uint64_t HumanSeedOf(std::uint64_t deployment_seed) { return DeriveSeed(deployment_seed, 1); }
std::uint64_t GoalSeedOf(std::uint64_t deployment_seed) { return DeriveSeed(deployment_seed, 2); }

std::uint64_t HashOf(std::string_view text) {
  internal::Fnv1a64 h;
  h.AddText(text);
  return h.value();
}

// g^R of the k-th deployment of a batch under `rule`; `coin` in [0, 1).
int RobotGoalOf(RobotGoalRule rule, std::size_t k, double coin) {
  switch (rule) {
    case RobotGoalRule::kGoal0:
      return 0;
    case RobotGoalRule::kGoal1:
      return 1;
    case RobotGoalRule::kAlternate:
      return static_cast<int>(k % 2);
    case RobotGoalRule::kUniform:
      return coin < 0.5 ? 0 : 1;
  }
  HINDSIGHT_CHECK(false);
  return 0;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// "real/<relative path without extension>/<track>/<start>", ',' -> '_'.
std::string RealId(const tracks::TrackFile& file, const tracks::Episode& e) {
  std::string stem = file.relative_path;
  if (const std::size_t dot = stem.rfind('.');
      dot != std::string::npos && stem.find('/', dot) == std::string::npos)
    stem.resize(dot);
  std::string id = fmt::format("real/{}/{}/{}", stem, e.track_id, e.start_index);
  for (char& c : id)
    if (c == ',' || static_cast<unsigned char>(c) < 0x20) c = '_';
  return id;
}

}  // namespace

std::span<const QualitativeCase> QualitativeCases() { return kCases; }

std::string_view ToString(RobotGoalRule rule) { return internal::NameOf(kGoalRuleNames, rule); }

RobotGoalRule ParseRobotGoalRule(std::string_view name) {
  return internal::ParseName(kGoalRuleNames, name, "robot goal");
}

std::uint64_t DeploymentSeed(std::uint64_t study_seed, DeploymentKind kind, std::uint64_t index) {
  return DeriveSeed(DeriveSeed(study_seed, StreamOf(kind)), index);
}

std::uint64_t SampleSeedOf(std::uint64_t deployment_seed) { return DeriveSeed(deployment_seed, 0); }

std::vector<DeploymentSetup> CaseSetups(std::uint64_t study_seed) {
  const SocialNavWorld& world = StudyWorld();
  const socialnav::SocialNavWorldOptions& o = world.options();
  std::vector<DeploymentSetup> setups;
  for (std::size_t c = 0; c < kCases.size(); ++c) {
    const QualitativeCase& qc = kCases[c];
    DeploymentSetup s;
    s.id = fmt::format("case-{}", qc.name);
    s.kind = DeploymentKind::kCase;
    s.case_name = qc.name;
    s.seed = DeploymentSeed(study_seed, DeploymentKind::kCase, c);
    s.context = {qc.behaviour_cue, qc.robot_goal};
    Rng rng(HumanSeedOf(s.seed));
    s.human_headings_rad = socialnav::RolloutHeadings(
        o.human, o.human_start, o.human_goals[static_cast<int>(qc.human_goal)], o.human_controller,
        o.num_steps, o.dt_s, &rng);
    s.human_positions_m = world.HumanPositions(s.human_headings_rad);
    s.intended_human_goal = qc.human_goal;
    setups.push_back(std::move(s));
  }
  return setups;
}

std::vector<DeploymentSetup> RandomSetups(int count, std::uint64_t study_seed, RobotGoalRule rule) {
  if (count < 0) ThrowInvalid("random deployments: count = {}: must be >= 0", count);
  const socialnav::RuleBasedGenerator generator(StudyWorld());
  std::vector<DeploymentSetup> setups;
  for (int i = 0; i < count; ++i) {
    DeploymentSetup s;
    s.id = fmt::format("random-{:04d}", i);
    s.kind = DeploymentKind::kRandom;
    s.seed = DeploymentSeed(study_seed, DeploymentKind::kRandom, static_cast<std::uint64_t>(i));
    Rng rng(HumanSeedOf(s.seed));
    const double coin = rng.Uniform();
    s.context.robot_goal = RobotGoalOf(rule, static_cast<std::size_t>(i), coin);
    s.context.behaviour_cue = rng.Uniform();
    const socialnav::SocialNavDemo demo = generator.Sample(s.context, rng);
    s.human_headings_rad = demo.human_headings_rad;
    s.human_positions_m = StudyWorld().HumanPositions(s.human_headings_rad);
    s.intended_human_goal = demo.human_goal;
    s.cue_noise = demo.cue_noise;
    setups.push_back(std::move(s));
  }
  return setups;
}

std::vector<tracks::TrackFile> ResolveTrackInputs(
    const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  std::vector<tracks::TrackFile> files;
  for (const fs::path& input : inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      // The data layout's dataset folders (citr/, eth_ucy/) are searched from
      // their parent, so that their files get the same relative paths (and so
      // ids, seeds and sources) as when the whole data folder is given; and
      // FindTrackFiles takes *.txt as ETH/UCY only inside a folder named
      // eth_ucy below the one searched.
      fs::path folder = input;
      if (folder.filename().empty()) folder = folder.parent_path();  // "eth_ucy/"
      const std::string name = folder.filename().string();
      const bool dataset = name == "citr" || name == "eth_ucy";
      const fs::path searched = dataset ? fs::absolute(folder).parent_path() : folder;
      std::size_t found = 0;
      for (tracks::TrackFile& f : tracks::FindTrackFiles(searched)) {
        if (f.kind == tracks::TrackFileKind::kCitrVehicle) continue;
        if (dataset && !f.relative_path.starts_with(name + "/")) continue;
        files.push_back(std::move(f));
        ++found;
      }
      if (found == 0)
        ThrowInvalid(
            "{}: no pedestrian track files in this folder (CITR `*_traj_ped_filtered.csv`, or "
            "ETH/UCY `*.txt` inside a folder named eth_ucy)",
            input.string());
      continue;
    }
    if (!fs::exists(input, ec)) ThrowIo("{}: no such track file or folder", input.string());
    tracks::TrackFile f;
    f.path = input;
    const std::string name = input.filename().string();
    f.relative_path = name;
    const std::string parent = input.parent_path().filename().string();
    if (EndsWith(name, "_traj_ped_filtered.csv")) {
      f.kind = tracks::TrackFileKind::kCitrPedestrians;
      f.source = parent.empty() ? "." : parent;
    } else if (input.extension() == ".txt") {
      f.kind = tracks::TrackFileKind::kEthUcy;
      f.source = (parent.empty() ? input.stem() : fs::path(parent) / input.stem()).generic_string();
    } else {
      ThrowInvalid(
          "{}: not a pedestrian track file: expected a CITR `*_traj_ped_filtered.csv` or an "
          "ETH/UCY `*.txt` file (frame agent_id x y), or a folder of them",
          input.string());
    }
    files.push_back(std::move(f));
  }
  return files;
}

std::string RealTrackOptions::Validate() const {
  if (std::string why = path.Validate(); !why.empty()) return "path." + why;
  if (std::string why = episode.Validate(); !why.empty()) return "episode." + why;
  if (episode.num_actions != StudyWorld().num_steps())
    return fmt::format("episode.num_actions = {}: must be the world's num_steps = {}",
                       episode.num_actions, StudyWorld().num_steps());
  if (std::abs(path.action_rate_hz * StudyWorld().dt_s() - 1.0) > 1e-9)
    return fmt::format("path.action_rate_hz = {}: must be the world's 1 / dt_s = {}",
                       path.action_rate_hz, 1.0 / StudyWorld().dt_s());
  return "";
}

int RealSetups::num_refused() const {
  int n = 0;
  for (const RealFileSummary& f : files) n += f.refused.empty() ? 0 : 1;
  return n;
}

RealSetups MakeRealSetups(const std::vector<tracks::TrackFile>& files,
                          const RealTrackOptions& options, std::uint64_t study_seed) {
  if (std::string why = options.Validate(); !why.empty()) ThrowInvalid("RealTrackOptions.{}", why);
  const SocialNavWorld& world = StudyWorld();
  const tracks::SceneAnchor anchor = socialnav::SceneAnchorOf(world);
  const tracks::ResampleOptions to_lidar{options.path.input_rate_hz, options.path.upsampling};
  const std::uint64_t noise_stream = DeriveSeed(study_seed, StreamOf(DeploymentKind::kReal));
  RealSetups out;
  for (const tracks::TrackFile& file : files) {
    RealFileSummary& summary = out.files.emplace_back();
    summary.relative_path = file.relative_path;
    summary.source = file.source;
    const std::vector<tracks::Track> loaded = tracks::LoadTrackFile(file);
    summary.tracks = static_cast<int>(loaded.size());
    if (!loaded.empty()) summary.recording_rate_hz = loaded[0].frame_rate_hz;
    for (const tracks::Track& track : loaded) {
      if (std::string refusal = tracks::ResampleRefusal(track, to_lidar); !refusal.empty()) {
        summary.refused = std::move(refusal);
        break;
      }
    }
    if (!summary.refused.empty()) continue;
    for (const tracks::Track& track : loaded) {
      tracks::HardwarePathOptions path_options = options.path;
      path_options.noise_seed =
          DeriveSeed(noise_stream, HashOf(file.relative_path + "#" + track.id));
      const tracks::HumanPath path = tracks::RunHardwarePath(track, path_options);
      const std::vector<tracks::Episode> episodes =
          tracks::SplitEpisodes(path, options.episode, anchor);
      summary.usable_tracks += episodes.empty() ? 0 : 1;
      summary.episodes += static_cast<int>(episodes.size());
      for (const tracks::Episode& e : episodes) {
        DeploymentSetup s;
        s.id = RealId(file, e);
        s.kind = DeploymentKind::kReal;
        s.seed = DeploymentSeed(study_seed, DeploymentKind::kReal, HashOf(s.id));
        const double coin = Rng(GoalSeedOf(s.seed)).Uniform();
        s.context.robot_goal = RobotGoalOf(options.robot_goal, out.setups.size(), coin);
        s.context.behaviour_cue = world.BehaviorCue(e.headings_rad);
        s.human_headings_rad = e.headings_rad;
        s.human_positions_m = e.positions_m;
        TrackProvenance& t = s.track.emplace();
        t.file = file.path.string();
        t.relative_path = file.relative_path;
        t.source = file.source;
        t.recording = std::string(tracks::ToString(e.source));
        t.track_id = e.track_id;
        t.recording_rate_hz = track.frame_rate_hz;
        t.interpolation = track.frame_rate_hz < options.path.input_rate_hz
                              ? std::string(tracks::ToString(options.path.upsampling))
                              : "none";
        t.noise_stddev_m = path_options.noise_stddev_m;
        t.noise_seed = path_options.noise_seed;
        t.start_index = e.start_index;
        t.start_time_s = e.start_time_s;
        t.initial_direction_rad = e.initial_direction_rad;
        t.interpolated = e.interpolated;
        t.stationary = e.stationary;
        out.setups.push_back(std::move(s));
      }
    }
  }
  return out;
}

SocialNavDeployment Deploy(const JointSampler& planner, const std::string& planner_spec,
                           const DeploymentSetup& setup, int num_samples) {
  SocialNavDeployment d = setup;
  d.planner_spec = planner_spec;
  d.planner_name = planner.name();
  d.num_samples = num_samples;
  d.sample_seed = SampleSeedOf(setup.seed);
  PlannerDecision decision =
      Decide(planner, StudyWorld(), setup.context, num_samples, d.sample_seed);
  d.samples_digest = std::move(decision.digest);
  d.executed_sample = decision.executed_sample;
  d.prediction = decision.prediction;
  d.robot_headings_rad = std::move(decision.robot_headings_rad);
  ComputeOutcome(StudyWorld(), &d);
  if (std::string why = ValidateDeployment(d); !why.empty())
    ThrowInvalid("deployment \"{}\": {}", d.id, why);
  return d;
}

bool IsDeploymentOfSetup(const SocialNavDeployment& stored, const DeploymentSetup& setup,
                         int num_samples) {
  if (stored.num_samples != num_samples || stored.sample_seed != SampleSeedOf(setup.seed))
    return false;
  // What Deploy would make of `setup`, with the planner's part (the fields
  // Deploy sets from the planner's decision) taken from `stored`.
  SocialNavDeployment expected = setup;
  expected.planner_spec = stored.planner_spec;
  expected.planner_name = stored.planner_name;
  expected.num_samples = num_samples;
  expected.sample_seed = SampleSeedOf(setup.seed);
  expected.samples_digest = stored.samples_digest;
  expected.executed_sample = stored.executed_sample;
  expected.prediction = stored.prediction;
  expected.robot_headings_rad = stored.robot_headings_rad;
  if (expected.robot_headings_rad.size() != setup.human_headings_rad.size()) return false;
  try {
    ComputeOutcome(StudyWorld(), &expected);
    return DeploymentToJson(expected) == DeploymentToJson(stored);
  } catch (const InvalidInput&) {  // the mix breaks a rule of the format: another setup
    return false;
  }
}

std::vector<SocialNavDeployment> DeployAll(const JointSampler& planner,
                                           const std::string& planner_spec,
                                           std::span<const DeploymentSetup> setups, int num_samples,
                                           int threads, Progress* progress) {
  std::vector<SocialNavDeployment> out(setups.size());
  ParallelFor(setups.size(), ResolveThreadCount(threads), [&](std::size_t i, int) {
    out[i] = Deploy(planner, planner_spec, setups[i], num_samples);
    if (progress != nullptr) progress->Advance();
  });
  return out;
}

std::vector<DeploymentCounts> CountByGroup(std::span<const SocialNavDeployment> deployments) {
  std::map<std::string, DeploymentCounts> by_group;
  for (const SocialNavDeployment& d : deployments) {
    const std::string group = d.track ? "real:" + d.track->source : std::string(ToString(d.kind));
    DeploymentCounts& g = by_group[group];
    g.group = group;
    g.deployments += 1;
    g.mispredicted += d.mispredicted ? 1 : 0;
    g.close_proximity += d.close_proximity ? 1 : 0;
  }
  std::vector<DeploymentCounts> out;
  for (auto& [name, g] : by_group) out.push_back(std::move(g));
  return out;
}

}  // namespace hindsight::socialnav::study
