#include "socialnav/study/format.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <span>

#include "core/error.h"
#include "driving/log/deployment.h"
#include "socialnav/study/names.h"
#include "socialnav/world/kinematics.h"
#include "storage/field_error.h"
#include "storage/json_guard.h"

namespace hindsight::socialnav::study {
namespace {

using Json = nlohmann::ordered_json;
using socialnav::HumanGoal;
using socialnav::kNumHumanGoals;
using socialnav::SocialNavWorld;

// Tolerances of the checks against the world and of the recomputed fields.
constexpr double kWorldTolerance = 1e-6;      // a hand-written log may round the geometry
constexpr double kStartTolerance_m = 1e-6;    // the first human position vs the world's start
constexpr double kRecomputeTolerance = 1e-9;  // relative, of min_distance_m and positions
constexpr double kFractionTolerance = 1e-9;

constexpr internal::NameTable<DeploymentKind, 3> kKindNames{{{DeploymentKind::kCase, "case"},
                                                             {DeploymentKind::kRandom, "random"},
                                                             {DeploymentKind::kReal, "real"}}};
constexpr internal::NameTable<HumanGoal, 3> kGoalNames{
    {{HumanGoal::kLeft, "left"}, {HumanGoal::kStraight, "straight"}, {HumanGoal::kRight, "right"}}};

bool Near(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max(1.0, std::abs(b));
}

std::string HumanGoalName(HumanGoal g) { return std::string(socialnav::ToString(g)); }

// ---- the world record ------------------------------------------------------

Json PoseJson(const socialnav::Pose2& p) { return Json::array({p.x_m, p.y_m, p.heading_rad}); }

template <std::size_t N>
Json PointsJson(const std::array<Point2, N>& points) {
  Json a = Json::array();
  for (const Point2& p : points) a.push_back(Json::array({p.x_m, p.y_m}));
  return a;
}

// The "world" object of StudyWorld(), the only world version 1 accepts.
const Json& StudyWorldJson() {
  static const Json world = [] {
    const socialnav::SocialNavWorldOptions& o = StudyWorld().options();
    Json w;
    w["dt_s"] = o.dt_s;
    w["num_steps"] = o.num_steps;
    w["robot_start"] = PoseJson(o.robot_start);
    w["human_start"] = PoseJson(o.human_start);
    w["robot_goals"] = PointsJson(o.robot_goals);
    w["human_goals"] = PointsJson(o.human_goals);
    w["robot_speed_mps"] = o.robot.speed_mps;
    w["human_speed_mps"] = o.human.speed_mps;
    w["proximity_radius_m"] = o.proximity_radius_m;
    return w;
  }();
  return world;
}

// The numbers of a (nested) array or a number, flattened; false when `j`
// holds anything else.
bool Flatten(const Json& j, std::vector<double>* out) {
  if (j.is_number()) {
    out->push_back(j.get<double>());
    return true;
  }
  if (!j.is_array()) return false;
  for (const Json& e : j)
    if (!Flatten(e, out)) return false;
  return true;
}

// The id rule: non-empty, printable (it keys tables and appears in one-line
// messages; quoted escaped here), no ',' (a --scene list item).
std::string CheckId(const std::string& id) {
  if (id.empty()) return "id = \"\": must not be empty";
  if (HasControlCharacter(id) || id.find(',') != std::string::npos)
    return fmt::format("id = {:?}: must be printable without ',' (it is a --scene list item)", id);
  return "";
}

// ---- reading ----------------------------------------------------------------

// Reads fields of one document; every error names the source, the deployment
// and the field path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  // Messages name the deployment from here on: an id that would break them
  // is refused first.
  void SetId(const std::string& id) {
    if (const std::string why = CheckId(id); !why.empty()) ThrowInvalid("{}: {}", source_, why);
    subject_ = fmt::format("deployment \"{}\"", id);
  }

  [[noreturn]] void Fail(const std::string& field, const Json* value, std::string_view rule) const {
    throw InvalidInput(FieldError(source_, subject_, field,
                                  value == nullptr ? "<missing>" : BriefJson(*value), rule));
  }
  [[noreturn]] void FailRule(const std::string& rule) const {
    ThrowInvalid("{}: {}{}{}", source_, subject_, subject_.empty() ? "" : ": ", rule);
  }

  static std::string Field(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }

  // The member `key` of the object at `path`; absent (or null) is an error
  // unless `optional`, then nullptr.
  const Json* Member(const Json& object, const std::string& path, const char* key,
                     bool optional = false) const {
    const auto it = object.find(key);
    if (it == object.end() || it->is_null()) {
      if (optional) return nullptr;
      Fail(Field(path, key), nullptr, "required");
    }
    return &*it;
  }
  const Json& Object(const Json& object, const std::string& path, const char* key) const {
    const Json& j = *Member(object, path, key);
    if (!j.is_object()) Fail(Field(path, key), &j, "must be an object");
    return j;
  }
  std::string String(const Json& object, const std::string& path, const char* key) const {
    const Json& j = *Member(object, path, key);
    if (!j.is_string()) Fail(Field(path, key), &j, "must be a string");
    return j.get<std::string>();
  }
  double Number(const Json& object, const std::string& path, const char* key) const {
    return NumberValue(*Member(object, path, key), Field(path, key));
  }
  double NumberValue(const Json& j, const std::string& field) const {
    if (!j.is_number()) Fail(field, &j, "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(field, &j, "must be finite");
    return v;
  }
  std::int64_t Integer(const Json& object, const std::string& path, const char* key) const {
    const Json& j = *Member(object, path, key);
    if (!j.is_number_integer()) Fail(Field(path, key), &j, "must be an integer");
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > std::uint64_t{INT32_MAX})
      Fail(Field(path, key), &j, "must fit a 32-bit integer");
    const std::int64_t v = j.get<std::int64_t>();
    if (v < INT32_MIN || v > INT32_MAX) Fail(Field(path, key), &j, "must fit a 32-bit integer");
    return v;
  }
  std::uint64_t Seed(const Json& object, const std::string& path, const char* key) const {
    const Json& j = *Member(object, path, key);
    if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<std::int64_t>() >= 0))
      Fail(Field(path, key), &j, "must be an integer in [0, 2^64)");
    return j.get<std::uint64_t>();
  }
  bool Bool(const Json& object, const std::string& path, const char* key) const {
    const Json& j = *Member(object, path, key);
    if (!j.is_boolean()) Fail(Field(path, key), &j, "must be true or false");
    return j.get<bool>();
  }
  HumanGoal Goal(const Json& j, const std::string& field) const {
    if (j.is_string())
      for (const auto& [goal, name] : kGoalNames)
        if (j.get<std::string>() == name) return goal;
    Fail(field, &j, "must be \"left\", \"straight\" or \"right\"");
  }
  // The array member `key` of exactly `size` elements, each read by
  // `element(value, "<field>[i]")`; `what` names the elements in messages.
  template <typename T, typename F>
  std::vector<T> Array(const Json& object, const std::string& path, const char* key,
                       std::size_t size, std::string_view what, F element) const {
    const Json& j = *Member(object, path, key);
    const std::string field = Field(path, key);
    if (!j.is_array() || j.size() != size)
      Fail(field, &j, fmt::format("must be an array of {} {}", size, what));
    std::vector<T> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(element(j[i], fmt::format("{}[{}]", field, i)));
    return out;
  }
  std::vector<double> Numbers(const Json& object, const std::string& path, const char* key,
                              std::size_t size) const {
    return Array<double>(object, path, key, size, "numbers",
                         [&](const Json& v, const std::string& at) { return NumberValue(v, at); });
  }
  std::vector<Point2> Points(const Json& object, const std::string& path, const char* key,
                             std::size_t size) const {
    return Array<Point2>(
        object, path, key, size, "[x, y] points", [&](const Json& v, const std::string& at) {
          if (!v.is_array() || v.size() != 2) Fail(at, &v, "must be [x, y]");
          return Point2{NumberValue(v[0], at + "[0]"), NumberValue(v[1], at + "[1]")};
        });
  }
  std::vector<bool> Bools(const Json& object, const std::string& path, const char* key,
                          std::size_t size) const {
    return Array<bool>(object, path, key, size, "booleans",
                       [&](const Json& v, const std::string& at) {
                         if (!v.is_boolean()) Fail(at, &v, "must be true or false");
                         return v.get<bool>();
                       });
  }

  // The "world" object must be StudyWorld()'s.
  void CheckWorld(const Json& world) const {
    for (const auto& [key, expected] : StudyWorldJson().items()) {
      const Json& j = *Member(world, "world", key.c_str());
      std::vector<double> got, want;
      Flatten(expected, &want);
      if (!Flatten(j, &got) || got.size() != want.size())
        Fail(Field("world", key), &j, fmt::format("must be {}", expected.dump()));
      for (std::size_t i = 0; i < want.size(); ++i)
        if (!Near(got[i], want[i], kWorldTolerance))
          Fail(Field("world", key), &j,
               fmt::format("expected {} (hindsight.socialnav/1 logs the default "
                           "social-navigation world of src/socialnav/world/world.h)",
                           expected.dump()));
    }
  }

 private:
  std::string source_;
  std::string subject_;  ///< `deployment "<id>"` once the id is read
};

// ---- the rules on the struct ------------------------------------------------

std::string CheckFinite(std::string_view field, std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      return fmt::format("{}[{}] = {}: must be finite", field, i, values[i]);
  return "";
}

bool IsDigest(const std::string& s) {
  constexpr std::string_view kPrefix = "fnv1a64:";
  if (s.size() != kPrefix.size() + 16 || !s.starts_with(kPrefix)) return false;
  return std::all_of(s.begin() + kPrefix.size(), s.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::string CheckTrack(const TrackProvenance& t, int T) {
  for (const auto& [name, value] :
       {std::pair{"file", &t.file}, std::pair{"source", &t.source},
        std::pair{"recording", &t.recording}, std::pair{"track_id", &t.track_id}})
    if (value->empty()) return fmt::format("track.{} = \"\": must not be empty", name);
  if (!(std::isfinite(t.recording_rate_hz) && t.recording_rate_hz > 0.0))
    return fmt::format("track.recording_rate_hz = {}: must be finite and > 0", t.recording_rate_hz);
  if (t.interpolation != "none" && t.interpolation != "linear")
    return fmt::format("track.interpolation = {:?}: must be \"none\" or \"linear\"",
                       t.interpolation);
  if (!(std::isfinite(t.noise_stddev_m) && t.noise_stddev_m >= 0.0))
    return fmt::format("track.noise_stddev_m = {}: must be finite and >= 0", t.noise_stddev_m);
  if (t.start_index < 0) return fmt::format("track.start_index = {}: must be >= 0", t.start_index);
  if (!std::isfinite(t.start_time_s) || !std::isfinite(t.initial_direction_rad))
    return fmt::format("track.start_time_s = {}, initial_direction_rad = {}: must be finite",
                       t.start_time_s, t.initial_direction_rad);
  if (static_cast<int>(t.stationary.size()) != T)
    return fmt::format("track.stationary has {} entries: expected num_steps = {}",
                       t.stationary.size(), T);
  return "";
}

}  // namespace

std::string_view ToString(DeploymentKind kind) { return internal::NameOf(kKindNames, kind); }

DeploymentKind ParseDeploymentKind(std::string_view name) {
  return internal::ParseName(kKindNames, name, "kind");
}

HumanGoal ParseHumanGoal(std::string_view name) {
  return internal::ParseName(kGoalNames, name, "human goal");
}

int TrackProvenance::num_stationary() const {
  return static_cast<int>(std::count(stationary.begin(), stationary.end(), true));
}

void ComputeOutcome(const SocialNavWorld& world, SocialNavDeployment* d) {
  const std::size_t T = static_cast<std::size_t>(world.num_steps());
  if (d->robot_headings_rad.size() != T || d->human_headings_rad.size() != T ||
      d->human_positions_m.size() != T + 1)
    ThrowInvalid(
        "ComputeOutcome: {} robot headings, {} human headings, {} human positions: expected {}, "
        "{}, {}",
        d->robot_headings_rad.size(), d->human_headings_rad.size(), d->human_positions_m.size(), T,
        T, T + 1);
  d->actual_human_goal = world.ClassifyHumanGoal(d->human_headings_rad);
  d->min_distance_m =
      socialnav::MinDistance(world.RobotPositions(d->robot_headings_rad), d->human_positions_m);
  d->close_proximity = d->min_distance_m < world.options().proximity_radius_m;
  d->mispredicted = d->actual_human_goal != d->prediction.goal;
}

std::string ValidateDeployment(const SocialNavDeployment& d) {
  const SocialNavWorld& world = StudyWorld();
  const int T = world.num_steps();
  if (std::string why = CheckId(d.id); !why.empty()) return why;
  if ((d.kind == DeploymentKind::kCase) != !d.case_name.empty())
    return fmt::format("case = {:?}: required for kind \"case\" only (kind = \"{}\")", d.case_name,
                       ToString(d.kind));
  if (!(d.context.behaviour_cue >= 0.0 && d.context.behaviour_cue <= 1.0))
    return fmt::format("context.behaviour_cue = {}: must be in [0, 1]", d.context.behaviour_cue);
  if (d.context.robot_goal != 0 && d.context.robot_goal != 1)
    return fmt::format("context.robot_goal = {}: must be 0 or 1", d.context.robot_goal);
  if (d.planner_spec.empty()) return "planner.spec = \"\": must not be empty";
  if (d.planner_name.empty()) return "planner.name = \"\": must not be empty";
  if (d.num_samples < 1)
    return fmt::format("planner.num_samples = {}: must be >= 1", d.num_samples);
  if (!IsDigest(d.samples_digest))
    return fmt::format("planner.samples_digest = {:?}: must be \"fnv1a64:\" and 16 hex digits",
                       d.samples_digest);
  if (d.executed_sample < 0 || d.executed_sample >= d.num_samples)
    return fmt::format("planner.executed_sample = {}: must be in [0, num_samples = {})",
                       d.executed_sample, d.num_samples);
  double sum = 0.0;
  for (int g = 0; g < kNumHumanGoals; ++g) {
    const double f = d.prediction.fractions[g];
    const double count = f * d.num_samples;
    if (!(f >= 0.0 && f <= 1.0) || std::abs(count - std::round(count)) > 1e-6)
      return fmt::format(
          "planner.human_goal_fractions.{} = {}: must be a count of samples / num_samples = {}",
          socialnav::ToString(static_cast<HumanGoal>(g)), f, d.num_samples);
    sum += f;
  }
  if (std::abs(sum - 1.0) > kFractionTolerance)
    return fmt::format("planner.human_goal_fractions sum to {}: must sum to 1", sum);
  if (d.prediction.goal != MostFrequentGoal(d.prediction.fractions))
    return fmt::format(
        "planner.predicted_human_goal = \"{}\": must be the most frequent goal of "
        "human_goal_fractions (\"{}\"; ties to left, then straight)",
        socialnav::ToString(d.prediction.goal),
        socialnav::ToString(MostFrequentGoal(d.prediction.fractions)));
  if (static_cast<int>(d.robot_headings_rad.size()) != T)
    return fmt::format("executed_robot.headings_rad has {} values: expected num_steps = {}",
                       d.robot_headings_rad.size(), T);
  if (std::string why = CheckFinite("executed_robot.headings_rad", d.robot_headings_rad);
      !why.empty())
    return why;
  if (static_cast<int>(d.human_headings_rad.size()) != T)
    return fmt::format("observed_human.headings_rad has {} values: expected num_steps = {}",
                       d.human_headings_rad.size(), T);
  if (std::string why = CheckFinite("observed_human.headings_rad", d.human_headings_rad);
      !why.empty())
    return why;
  if (static_cast<int>(d.human_positions_m.size()) != T + 1)
    return fmt::format("observed_human.positions_m has {} points: expected num_steps + 1 = {}",
                       d.human_positions_m.size(), T + 1);
  for (std::size_t i = 0; i < d.human_positions_m.size(); ++i) {
    const Point2& p = d.human_positions_m[i];
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m))
      return fmt::format("observed_human.positions_m[{}] = [{}, {}]: must be finite", i, p.x_m,
                         p.y_m);
  }
  const Point2 start = world.options().human_start.position();
  if (std::hypot(d.human_positions_m[0].x_m - start.x_m, d.human_positions_m[0].y_m - start.y_m) >
      kStartTolerance_m)
    return fmt::format(
        "observed_human.positions_m[0] = [{}, {}]: must be the world's human start "
        "[{}, {}]",
        d.human_positions_m[0].x_m, d.human_positions_m[0].y_m, start.x_m, start.y_m);
  if (d.kind != DeploymentKind::kReal) {
    const std::vector<Point2> walker = world.HumanPositions(d.human_headings_rad);
    for (std::size_t i = 0; i < walker.size(); ++i)
      if (!Near(d.human_positions_m[i].x_m, walker[i].x_m, kRecomputeTolerance) ||
          !Near(d.human_positions_m[i].y_m, walker[i].y_m, kRecomputeTolerance))
        return fmt::format(
            "observed_human.positions_m[{}] = [{}, {}]: expected [{}, {}], the constant-speed "
            "walker's position of the headings (kind \"{}\")",
            i, d.human_positions_m[i].x_m, d.human_positions_m[i].y_m, walker[i].x_m, walker[i].y_m,
            ToString(d.kind));
  }
  if (d.cue_noise && !std::isfinite(*d.cue_noise))
    return fmt::format("observed_human.cue_noise = {}: must be finite", *d.cue_noise);
  if (d.kind == DeploymentKind::kReal && d.intended_human_goal)
    return "observed_human.intended_goal: must be absent for kind \"real\"";
  if ((d.kind == DeploymentKind::kReal) != d.track.has_value())
    return fmt::format("track: required for kind \"real\" and only for it (kind = \"{}\")",
                       ToString(d.kind));
  if (d.track)
    if (std::string why = CheckTrack(*d.track, T); !why.empty()) return why;

  SocialNavDeployment expected = d;
  ComputeOutcome(world, &expected);
  if (d.actual_human_goal != expected.actual_human_goal)
    return fmt::format(
        "outcome.human_goal = \"{}\": expected \"{}\" (ClassifyHumanGoal of the observed "
        "headings)",
        socialnav::ToString(d.actual_human_goal), socialnav::ToString(expected.actual_human_goal));
  if (!Near(d.min_distance_m, expected.min_distance_m, kRecomputeTolerance))
    return fmt::format(
        "outcome.min_distance_m = {}: expected {} (recomputed from the headings and positions)",
        d.min_distance_m, expected.min_distance_m);
  if (d.close_proximity != expected.close_proximity)
    return fmt::format("outcome.close_proximity = {}: expected {} (min_distance_m < {} m)",
                       d.close_proximity, expected.close_proximity,
                       world.options().proximity_radius_m);
  if (d.mispredicted != expected.mispredicted)
    return fmt::format(
        "outcome.mispredicted = {}: expected {} (human_goal != planner.predicted_human_goal)",
        d.mispredicted, expected.mispredicted);
  return "";
}

std::string DeploymentToJson(const SocialNavDeployment& d, int indent) {
  if (std::string why = ValidateDeployment(d); !why.empty())
    ThrowInvalid("deployment \"{}\": {}", d.id, why);
  Json j;
  j["format"] = kSocialNavFormat;
  j["id"] = d.id;
  j["kind"] = ToString(d.kind);
  if (d.kind == DeploymentKind::kCase) j["case"] = d.case_name;
  j["seed"] = d.seed;
  j["world"] = StudyWorldJson();
  j["context"] = {{"behaviour_cue", d.context.behaviour_cue}, {"robot_goal", d.context.robot_goal}};
  Json fractions;
  for (int g = 0; g < kNumHumanGoals; ++g)
    fractions[HumanGoalName(static_cast<HumanGoal>(g))] = d.prediction.fractions[g];
  j["planner"] = {{"spec", d.planner_spec},
                  {"name", d.planner_name},
                  {"num_samples", d.num_samples},
                  {"sample_seed", d.sample_seed},
                  {"samples_digest", d.samples_digest},
                  {"executed_rule", kMostLikelySampleRule},
                  {"executed_sample", d.executed_sample},
                  {"human_goal_fractions", fractions},
                  {"predicted_human_goal", HumanGoalName(d.prediction.goal)}};
  j["executed_robot"] = {{"headings_rad", d.robot_headings_rad}};
  Json human;
  human["headings_rad"] = d.human_headings_rad;
  Json positions = Json::array();
  for (const Point2& p : d.human_positions_m) positions.push_back(Json::array({p.x_m, p.y_m}));
  human["positions_m"] = positions;
  if (d.intended_human_goal) human["intended_goal"] = HumanGoalName(*d.intended_human_goal);
  if (d.cue_noise) human["cue_noise"] = *d.cue_noise;
  j["observed_human"] = human;
  j["outcome"] = {{"human_goal", HumanGoalName(d.actual_human_goal)},
                  {"min_distance_m", d.min_distance_m},
                  {"close_proximity", d.close_proximity},
                  {"mispredicted", d.mispredicted}};
  if (d.track) {
    const TrackProvenance& t = *d.track;
    j["track"] = {{"file", t.file},
                  {"relative_path", t.relative_path},
                  {"source", t.source},
                  {"recording", t.recording},
                  {"track_id", t.track_id},
                  {"recording_rate_hz", t.recording_rate_hz},
                  {"interpolation", t.interpolation},
                  {"noise_stddev_m", t.noise_stddev_m},
                  {"noise_seed", t.noise_seed},
                  {"start_index", t.start_index},
                  {"start_time_s", t.start_time_s},
                  {"initial_direction_rad", t.initial_direction_rad},
                  {"interpolated", t.interpolated},
                  {"stationary", t.stationary},
                  {"num_stationary", t.num_stationary()}};
  }
  return j.dump(indent);
}

SocialNavDeployment ParseDeploymentJson(std::string_view text, const std::string& source) {
  Reader r(source);
  const Json j = ParseJsonText(text, source);
  if (!j.is_object()) r.Fail("(document)", &j, "must be a JSON object");
  const Json* format = r.Member(j, "", "format");
  if (!format->is_string() || format->get<std::string>() != kSocialNavFormat)
    r.Fail("format", format, fmt::format("must be \"{}\"", kSocialNavFormat));
  SocialNavDeployment d;
  d.id = r.String(j, "", "id");
  r.SetId(d.id);
  const Json& kind = *r.Member(j, "", "kind");
  if (!kind.is_string()) r.Fail("kind", &kind, "must be \"case\", \"random\" or \"real\"");
  try {
    d.kind = ParseDeploymentKind(kind.get<std::string>());
  } catch (const InvalidInput&) {
    r.Fail("kind", &kind, "must be \"case\", \"random\" or \"real\"");
  }
  if (d.kind == DeploymentKind::kCase) d.case_name = r.String(j, "", "case");
  d.seed = r.Seed(j, "", "seed");
  r.CheckWorld(r.Object(j, "", "world"));
  const int T = StudyWorld().num_steps();

  const Json& context = r.Object(j, "", "context");
  d.context.behaviour_cue = r.Number(context, "context", "behaviour_cue");
  d.context.robot_goal = static_cast<int>(r.Integer(context, "context", "robot_goal"));

  const Json& planner = r.Object(j, "", "planner");
  d.planner_spec = r.String(planner, "planner", "spec");
  d.planner_name = r.String(planner, "planner", "name");
  d.num_samples = static_cast<int>(r.Integer(planner, "planner", "num_samples"));
  d.sample_seed = r.Seed(planner, "planner", "sample_seed");
  d.samples_digest = r.String(planner, "planner", "samples_digest");
  const Json& rule = *r.Member(planner, "planner", "executed_rule");
  if (rule != kMostLikelySampleRule)
    r.Fail("planner.executed_rule", &rule, fmt::format("must be \"{}\"", kMostLikelySampleRule));
  d.executed_sample = static_cast<int>(r.Integer(planner, "planner", "executed_sample"));
  const Json& fractions = r.Object(planner, "planner", "human_goal_fractions");
  for (int g = 0; g < kNumHumanGoals; ++g)
    d.prediction.fractions[g] = r.Number(fractions, "planner.human_goal_fractions",
                                         HumanGoalName(static_cast<HumanGoal>(g)).c_str());
  d.prediction.goal =
      r.Goal(*r.Member(planner, "planner", "predicted_human_goal"), "planner.predicted_human_goal");

  const Json& robot = r.Object(j, "", "executed_robot");
  d.robot_headings_rad = r.Numbers(robot, "executed_robot", "headings_rad", T);
  const Json& human = r.Object(j, "", "observed_human");
  d.human_headings_rad = r.Numbers(human, "observed_human", "headings_rad", T);
  d.human_positions_m = r.Points(human, "observed_human", "positions_m", T + 1);
  if (const Json* g = r.Member(human, "observed_human", "intended_goal", true))
    d.intended_human_goal = r.Goal(*g, "observed_human.intended_goal");
  if (const Json* e = r.Member(human, "observed_human", "cue_noise", true))
    d.cue_noise = r.NumberValue(*e, "observed_human.cue_noise");

  const Json& outcome = r.Object(j, "", "outcome");
  d.actual_human_goal = r.Goal(*r.Member(outcome, "outcome", "human_goal"), "outcome.human_goal");
  d.min_distance_m = r.Number(outcome, "outcome", "min_distance_m");
  d.close_proximity = r.Bool(outcome, "outcome", "close_proximity");
  d.mispredicted = r.Bool(outcome, "outcome", "mispredicted");

  if (d.kind == DeploymentKind::kReal) {
    const Json& track = r.Object(j, "", "track");
    TrackProvenance& t = d.track.emplace();
    t.file = r.String(track, "track", "file");
    t.relative_path = r.String(track, "track", "relative_path");
    t.source = r.String(track, "track", "source");
    t.recording = r.String(track, "track", "recording");
    t.track_id = r.String(track, "track", "track_id");
    t.recording_rate_hz = r.Number(track, "track", "recording_rate_hz");
    t.interpolation = r.String(track, "track", "interpolation");
    t.noise_stddev_m = r.Number(track, "track", "noise_stddev_m");
    t.noise_seed = r.Seed(track, "track", "noise_seed");
    t.start_index = static_cast<int>(r.Integer(track, "track", "start_index"));
    t.start_time_s = r.Number(track, "track", "start_time_s");
    t.initial_direction_rad = r.Number(track, "track", "initial_direction_rad");
    t.interpolated = r.Bool(track, "track", "interpolated");
    t.stationary = r.Bools(track, "track", "stationary", T);
    const Json& count = *r.Member(track, "track", "num_stationary");
    if (count != t.num_stationary())
      r.Fail("track.num_stationary", &count,
             fmt::format("expected {} (the true entries of stationary)", t.num_stationary()));
  }
  if (std::string why = ValidateDeployment(d); !why.empty()) r.FailRule(why);
  return d;
}

}  // namespace hindsight::socialnav::study
