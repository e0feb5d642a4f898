#include "driving/io/deployment_json.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "driving/io/scene_rules.h"
#include "storage/atomic_file.h"
#include "storage/json_guard.h"

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;

// Line and column (1-based) of byte `offset` of `text`.
std::string Position(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const std::size_t line = 1 + std::count(text.begin(), text.begin() + offset, '\n');
  const std::size_t line_start = text.rfind('\n', offset == 0 ? 0 : offset - 1);
  const std::size_t column =
      line_start == std::string_view::npos || offset == 0 ? offset + 1 : offset - line_start;
  return fmt::format("line {}, column {}", line, column);
}

// `scene "<id>": ` when the text holds `"scene": "<id>"` before byte `end`
// (an id without escapes), else "": a cheap look for the scene id of a
// document that does not parse, so that its error can still name the scene.
std::string SceneHint(std::string_view text, std::size_t end) {
  constexpr std::string_view kKey = "\"scene\"";
  const std::string_view head = text.substr(0, std::min(end, text.size()));
  for (std::size_t at = head.find(kKey); at != std::string_view::npos;
       at = head.find(kKey, at + 1)) {
    std::size_t i = head.find_first_not_of(" \t\r\n", at + kKey.size());
    if (i == std::string_view::npos || head[i] != ':') continue;
    i = head.find_first_not_of(" \t\r\n", i + 1);
    if (i == std::string_view::npos || head[i] != '"') continue;
    const std::size_t close = head.find_first_of("\"\\\n", i + 1);
    if (close == std::string_view::npos || head[close] != '"' || close == i + 1) continue;
    return fmt::format("scene \"{}\": ", head.substr(i + 1, close - i - 1));
  }
  return "";
}

// The literal at byte `at` of `text` when it is one of the non-finite
// numbers that JSON lacks but other writers emit (Python's json.dump writes
// NaN, Infinity, -Infinity), else "". `at` is where nlohmann stopped: on the
// letter, after a leading '-'; *start is set to where the literal begins.
std::string_view NonFiniteLiteralAt(std::string_view text, std::size_t at, std::size_t* start) {
  if (at >= text.size()) return {};
  *start = at > 0 && text[at - 1] == '-' ? at - 1 : at;
  for (std::string_view literal : {"-Infinity", "Infinity", "-NaN", "NaN"})
    if (text.substr(*start).starts_with(literal)) return literal;
  return {};
}

// Parses JSON text; turns nlohmann's errors into one InvalidInput line.
// Keys must be unique within an object (nlohmann would keep the last one
// silently, e.g. two "a1" entries of `states`); nesting is bounded.
Json ParseSceneJsonText(std::string_view text, const std::string& source) {
  try {
    return ParseBoundedJson(text, source, [&] { return SceneHint(text, text.size()); });
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based: the character nlohmann could not read.
    std::size_t at = 0;
    const std::string_view literal =
        e.byte > 0 ? NonFiniteLiteralAt(text, e.byte - 1, &at) : std::string_view();
    if (!literal.empty())
      ThrowInvalid("{}: {}{}: {} is not a number in JSON: numbers must be finite", source,
                   SceneHint(text, at), Position(text, at), literal);
    ThrowInvalid("{}: not valid JSON: {}", source, JsonErrorText(e));
  } catch (const Json::out_of_range& e) {
    // A number too large for float64 (1e999): nlohmann names the literal, not
    // where it is; find it.
    const std::string what = JsonErrorText(e);
    const std::size_t q0 = what.find('\''), q1 = what.rfind('\'');
    std::string where, scene;
    if (q0 != std::string::npos && q1 > q0) {
      const std::size_t at = text.find(what.substr(q0 + 1, q1 - q0 - 1));
      if (at != std::string_view::npos) {
        where = " at " + Position(text, at);
        scene = SceneHint(text, at);
      }
    }
    ThrowInvalid("{}: {}{}{}: numbers must be finite float64 values", source, scene, what, where);
  }
}

// Typed access to a parsed document; every failure is one field error.
class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  void set_scene(const std::string& scene) { scene_ = scene; }

  [[noreturn]] void Fail(const std::string& path, const std::string& value,
                         const std::string& rule) const {
    throw InvalidInput(FieldErrorMessage(source_, scene_, path, value, rule));
  }

  // obj[key], which must exist; `path` is the path of the member.
  const Json& Required(const Json& obj, const char* key, const std::string& path) const {
    const auto it = obj.find(key);
    if (it == obj.end()) Fail(path, "<missing>", "required field");
    return *it;
  }
  // obj[key] or nullptr when absent or null.
  static const Json* Optional(const Json& obj, const char* key) {
    const auto it = obj.find(key);
    return it == obj.end() || it->is_null() ? nullptr : &*it;
  }

  const Json& Object(const Json& j, const std::string& path) const {
    if (!j.is_object()) Fail(path, BriefJson(j), "must be a JSON object");
    return j;
  }
  const Json& Array(const Json& j, const std::string& path) const {
    if (!j.is_array()) Fail(path, BriefJson(j), "must be a JSON array");
    return j;
  }
  const Json& Array(const Json& j, std::size_t size, const std::string& path,
                    const char* what) const {
    if (!j.is_array() || j.size() != size) Fail(path, BriefJson(j), what);
    return j;
  }
  std::string String(const Json& j, const std::string& path) const {
    if (!j.is_string()) Fail(path, BriefJson(j), "must be a string");
    return j.get<std::string>();
  }
  bool Bool(const Json& j, const std::string& path) const {
    if (!j.is_boolean()) Fail(path, BriefJson(j), "must be true or false");
    return j.get<bool>();
  }
  double Number(const Json& j, const std::string& path) const {
    if (!j.is_number()) Fail(path, BriefJson(j), "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(path, BriefJson(j), "must be a finite number");
    return v;
  }
  std::int64_t Integer(const Json& j, const std::string& path) const {
    // An integer literal beyond 64 bits (-2^63 - 1) reaches us as a float.
    if (j.is_number_float() && std::abs(j.get<double>()) >= 0x1p63 &&
        std::floor(j.get<double>()) == j.get<double>())
      Fail(path, BriefJson(j), "must fit in a signed 64-bit integer");
    if (!j.is_number_integer()) Fail(path, BriefJson(j), "must be an integer");
    if (j.is_number_unsigned() &&
        j.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      Fail(path, BriefJson(j), "must fit in a signed 64-bit integer");
    return j.get<std::int64_t>();
  }
  int Int(const Json& j, const std::string& path) const {
    const std::int64_t v = Integer(j, path);
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      Fail(path, BriefJson(j), "out of range of a 32-bit integer");
    return static_cast<int>(v);
  }
  State StateRow(const Json& j, const std::string& path) const {
    Array(j, 4, path, "must be a row of 4 numbers [x, y, heading, speed]");
    return {Number(j[0], path + "[0]"), Number(j[1], path + "[1]"), Number(j[2], path + "[2]"),
            Number(j[3], path + "[3]")};
  }
  Point2 PointRow(const Json& j, const std::string& path) const {
    Array(j, 2, path, "must be a row of 2 numbers [x, y]");
    return {Number(j[0], path + "[0]"), Number(j[1], path + "[1]")};
  }
  std::vector<double> Numbers(const Json& j, const std::string& path) const {
    Array(j, path);
    std::vector<double> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) out.push_back(Number(j[i], Index(path, i)));
    return out;
  }

  static std::string Index(const std::string& path, std::size_t i) {
    return fmt::format("{}[{}]", path, i);
  }

  Deployment ParseScene(const Json& doc);

 private:
  Lane ParseLane(const Json& j, const std::string& path) const;
  Agent ParseAgent(const Json& j, const std::string& path) const;
  Replan ParseReplan(const Json& j, const std::string& path) const;

  // The index of the agent with this id in `agents`, -1 when none (a hash
  // lookup: a linear FindAgent per state and prediction made a scene of
  // many agents quadratic to read).
  int AgentIndex(const std::string& id) const {
    const auto it = agent_index_.find(id);
    return it == agent_index_.end() ? -1 : it->second;
  }

  const std::string& source_;
  std::string scene_;
  std::unordered_map<std::string, int> agent_index_;  ///< id -> index in agents
};

Lane Reader::ParseLane(const Json& j, const std::string& path) const {
  Object(j, path);
  Lane lane;
  lane.id = String(Required(j, "id", path + ".id"), path + ".id");
  const std::string cpath = path + ".centerline";
  const Json& centerline = Array(Required(j, "centerline", cpath), cpath);
  for (std::size_t i = 0; i < centerline.size(); ++i)
    lane.centerline.push_back(PointRow(centerline[i], Index(cpath, i)));
  lane.width_m = Number(Required(j, "width_m", path + ".width_m"), path + ".width_m");
  if (const Json* left = Optional(j, "left")) lane.left = String(*left, path + ".left");
  if (const Json* right = Optional(j, "right")) lane.right = String(*right, path + ".right");
  if (const Json* successors = Optional(j, "successors")) {
    const std::string spath = path + ".successors";
    Array(*successors, spath);
    for (std::size_t i = 0; i < successors->size(); ++i)
      lane.successors.push_back(String((*successors)[i], Index(spath, i)));
  }
  if (const Json* limit = Optional(j, "speed_limit_mps"))
    lane.speed_limit_mps = Number(*limit, path + ".speed_limit_mps");
  return lane;
}

Agent Reader::ParseAgent(const Json& j, const std::string& path) const {
  Object(j, path);
  Agent a;
  a.id = String(Required(j, "id", path + ".id"), path + ".id");
  a.type = String(Required(j, "type", path + ".type"), path + ".type");
  a.size.length_m = Number(Required(j, "length_m", path + ".length_m"), path + ".length_m");
  a.size.width_m = Number(Required(j, "width_m", path + ".width_m"), path + ".width_m");
  if (const Json* ego = Optional(j, "ego")) a.is_ego = Bool(*ego, path + ".ego");
  return a;
}

Replan Reader::ParseReplan(const Json& j, const std::string& path) const {
  Object(j, path);
  Replan r;
  r.step = Integer(Required(j, "step", path + ".step"), path + ".step");
  const std::string cpath = path + ".candidates";
  const Json& candidates = Array(Required(j, "candidates", cpath), cpath);
  r.num_candidates = static_cast<int>(candidates.size());
  r.horizon =
      candidates.empty() || !candidates[0].is_array() ? 0 : static_cast<int>(candidates[0].size());
  // K and H are checked here already: the predictions below are shaped by H.
  if (r.num_candidates < 1) Fail(cpath, "0 candidates", "must have at least 1 candidate");
  if (r.horizon < 1 && candidates[0].is_array())
    Fail(cpath + "[0]", "0 rows", "every candidate must have H >= 1 rows");
  r.candidates.reserve(static_cast<std::size_t>(r.num_candidates) * r.horizon);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const std::string kpath = Index(cpath, k);
    const Json& rows = Array(candidates[k], kpath);
    if (rows.size() != static_cast<std::size_t>(r.horizon))
      Fail(kpath, fmt::format("{} rows", rows.size()),
           fmt::format("every candidate must have the same H rows (candidates[0] has {})",
                       r.horizon));
    for (std::size_t h = 0; h < rows.size(); ++h)
      r.candidates.push_back(StateRow(rows[h], Index(kpath, h)));
  }
  r.executed = Int(Required(j, "executed", path + ".executed"), path + ".executed");
  if (const Json* predictions = Optional(j, "predictions")) {
    const std::string ppath = path + ".predictions";
    Object(*predictions, ppath);
    for (const auto& [id, pj] : predictions->items()) {
      const std::string apath = ppath + "." + id;
      HumanPrediction p;
      p.agent = AgentIndex(id);
      if (p.agent < 0) Fail(apath, BriefJson(pj), "no agent with this id in agents");
      Object(pj, apath);
      p.probs = Numbers(Required(pj, "probs", apath + ".probs"), apath + ".probs");
      const std::string mpath = apath + ".modes";
      const Json& modes = Array(Required(pj, "modes", mpath), mpath);
      p.num_modes = static_cast<int>(modes.size());
      p.horizon = r.horizon;
      p.modes.reserve(static_cast<std::size_t>(p.num_modes) * p.horizon);
      for (std::size_t m = 0; m < modes.size(); ++m) {
        const std::string rpath = Index(mpath, m);
        const Json& rows = Array(modes[m], rpath);
        if (rows.size() != static_cast<std::size_t>(r.horizon))
          Fail(
              rpath, fmt::format("{} rows", rows.size()),
              fmt::format("every mode must have H = {} rows (the candidates' horizon)", r.horizon));
        for (std::size_t h = 0; h < rows.size(); ++h)
          p.modes.push_back(PointRow(rows[h], Index(rpath, h)));
      }
      r.predictions.push_back(std::move(p));
    }
    // The model keeps predictions in agents order (the file may not).
    std::sort(r.predictions.begin(), r.predictions.end(),
              [](const HumanPrediction& a, const HumanPrediction& b) { return a.agent < b.agent; });
  }
  if (const Json* rewards = Optional(j, "predicted_rewards"))
    r.predicted_rewards = Numbers(*rewards, path + ".predicted_rewards");
  return r;
}

Deployment Reader::ParseScene(const Json& doc) {
  if (!doc.is_object()) Fail("(document)", BriefJson(doc), "must be a JSON object");
  // A format error names the scene too, when the document has a string id.
  if (const auto scene = doc.find("scene"); scene != doc.end() && scene->is_string())
    set_scene(scene->get<std::string>());
  const auto format = doc.find("format");
  if (format == doc.end())
    Fail("format", "<missing>", fmt::format("must be \"{}\"", kDeploymentFormat));
  if (!format->is_string() || format->get<std::string>() != kDeploymentFormat)
    Fail("format", BriefJson(*format), fmt::format("must be \"{}\"", kDeploymentFormat));

  Deployment d;
  d.scene = String(Required(doc, "scene", "scene"), "scene");
  // Every later message names the scene (an empty id is reported by Validate).
  set_scene(d.scene);
  d.dt_s = Number(Required(doc, "dt_s", "dt_s"), "dt_s");
  d.seed = Integer(Required(doc, "seed", "seed"), "seed");

  const Json& map = Object(Required(doc, "map", "map"), "map");
  const Json& lanes = Array(Required(map, "lanes", "map.lanes"), "map.lanes");
  for (std::size_t i = 0; i < lanes.size(); ++i)
    d.map.lanes.push_back(ParseLane(lanes[i], Index("map.lanes", i)));

  const Json& agents = Array(Required(doc, "agents", "agents"), "agents");
  if (agents.size() > LogLimits::kMaxAgents)  // before any work per agent
    Fail("agents", fmt::format("[{} agents]", agents.size()),
         fmt::format("at most {} agents a scene", LogLimits::kMaxAgents));
  for (std::size_t i = 0; i < agents.size(); ++i)
    d.agents.push_back(ParseAgent(agents[i], Index("agents", i)));
  // Duplicate ids must be reported before `states` is matched to agents.
  agent_index_.reserve(d.agents.size());
  for (std::size_t i = 0; i < d.agents.size(); ++i)
    if (!agent_index_.emplace(d.agents[i].id, static_cast<int>(i)).second)
      Fail(Index("agents", i) + ".id", fmt::format("\"{}\"", d.agents[i].id), "duplicate agent id");

  const Json& states = Object(Required(doc, "states", "states"), "states");
  for (const auto& [id, rows] : states.items()) {
    const std::string path = "states." + id;
    const int index = AgentIndex(id);
    if (index < 0) Fail(path, BriefJson(rows), "no agent with this id in agents");
    Array(rows, path);
    Agent& a = d.agents[index];
    a.rows.reserve(rows.size());
    a.observed.reserve(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const bool seen = !rows[r].is_null();
      a.rows.push_back(seen ? StateRow(rows[r], Index(path, r)) : State{});
      a.observed.push_back(seen ? 1 : 0);
    }
  }

  const Json& reward = Object(Required(doc, "reward", "reward"), "reward");
  d.reward.name = String(Required(reward, "name", "reward.name"), "reward.name");
  if (const Json* params = Optional(reward, "params")) {
    Object(*params, "reward.params");
    for (const auto& [name, value] : params->items())
      d.reward.params.emplace_back(name, Number(value, "reward.params." + name));
  }

  const Json& replans = Array(Required(doc, "replans", "replans"), "replans");
  d.replans.reserve(replans.size());
  for (std::size_t i = 0; i < replans.size(); ++i)
    d.replans.push_back(ParseReplan(replans[i], Index("replans", i)));

  if (const Json* measures = Optional(doc, "closed_loop")) {
    Object(*measures, "closed_loop");
    for (const auto& [name, value] : measures->items())
      d.closed_loop.emplace_back(name, Number(value, "closed_loop." + name));
  }
  if (const Json* provenance = Optional(doc, "provenance")) {
    Object(*provenance, "provenance");
    for (const auto& [key, value] : provenance->items())
      d.provenance.emplace_back(key, String(value, "provenance." + key));
  }
  return d;
}

Deployment SceneFromJson(const Json& doc, const std::string& source) {
  Deployment d = Reader(source).ParseScene(doc);
  ValidateScene(d, source);
  return d;
}

Json StateJson(const State& s) { return Json::array({s.x_m, s.y_m, s.heading_rad, s.speed_mps}); }
Json PointJson(const Point2& p) { return Json::array({p.x_m, p.y_m}); }
Json OptionalString(const std::optional<std::string>& s) { return s ? Json(*s) : Json(nullptr); }

Json SceneToJson(const Deployment& d) {
  Json doc = Json::object();
  doc["format"] = kDeploymentFormat;
  doc["scene"] = d.scene;
  doc["dt_s"] = d.dt_s;
  doc["seed"] = d.seed;

  Json lanes = Json::array();
  for (const Lane& lane : d.map.lanes) {
    Json l = Json::object();
    l["id"] = lane.id;
    Json centerline = Json::array();
    for (const Point2& p : lane.centerline) centerline.push_back(PointJson(p));
    l["centerline"] = std::move(centerline);
    l["width_m"] = lane.width_m;
    l["left"] = OptionalString(lane.left);
    l["right"] = OptionalString(lane.right);
    l["successors"] = lane.successors;
    if (lane.speed_limit_mps) l["speed_limit_mps"] = *lane.speed_limit_mps;
    lanes.push_back(std::move(l));
  }
  doc["map"] = Json{{"lanes", std::move(lanes)}};

  Json agents = Json::array();
  Json states = Json::object();
  for (const Agent& a : d.agents) {
    agents.push_back(Json{{"id", a.id},
                          {"type", a.type},
                          {"length_m", a.size.length_m},
                          {"width_m", a.size.width_m},
                          {"ego", a.is_ego}});
    Json rows = Json::array();
    for (std::size_t r = 0; r < a.rows.size(); ++r)
      rows.push_back(a.observed[r] ? StateJson(a.rows[r]) : Json(nullptr));
    states[a.id] = std::move(rows);
  }
  doc["agents"] = std::move(agents);
  doc["states"] = std::move(states);

  Json params = Json::object();
  for (const auto& [name, value] : d.reward.params) params[name] = value;
  doc["reward"] = Json{{"name", d.reward.name}, {"params", std::move(params)}};

  Json replans = Json::array();
  for (const Replan& r : d.replans) {
    Json rj = Json::object();
    rj["step"] = r.step;
    Json candidates = Json::array();
    for (int k = 0; k < r.num_candidates; ++k) {
      Json rows = Json::array();
      for (int h = 0; h < r.horizon; ++h) rows.push_back(StateJson(r.candidate(k, h)));
      candidates.push_back(std::move(rows));
    }
    rj["candidates"] = std::move(candidates);
    rj["executed"] = r.executed;
    if (!r.predictions.empty()) {
      Json predictions = Json::object();
      for (const HumanPrediction& p : r.predictions) {
        Json modes = Json::array();
        for (int m = 0; m < p.num_modes; ++m) {
          Json rows = Json::array();
          for (int h = 0; h < p.horizon; ++h) rows.push_back(PointJson(p.at(m, h)));
          modes.push_back(std::move(rows));
        }
        predictions[d.agents[p.agent].id] = Json{{"probs", p.probs}, {"modes", std::move(modes)}};
      }
      rj["predictions"] = std::move(predictions);
    }
    if (r.predicted_rewards) rj["predicted_rewards"] = *r.predicted_rewards;
    replans.push_back(std::move(rj));
  }
  doc["replans"] = std::move(replans);
  if (!d.closed_loop.empty()) {
    Json measures = Json::object();
    for (const auto& [name, value] : d.closed_loop) measures[name] = value;
    doc["closed_loop"] = std::move(measures);
  }
  if (!d.provenance.empty()) {
    Json provenance = Json::object();
    for (const auto& [key, value] : d.provenance) provenance[key] = value;
    doc["provenance"] = std::move(provenance);
  }
  return doc;
}

bool IsBlank(std::string_view line) {
  return line.find_first_not_of(" \t\r\n") == std::string_view::npos;
}

// "64 MiB": the size limit in messages.
std::string DocumentLimit() { return fmt::format("{} MiB", LogLimits::kMaxDocumentBytes >> 20); }

[[noreturn]] void ThrowDocumentTooLarge(const std::string& source, std::string_view what) {
  ThrowInvalid(
      "{}: {} is over {}, the most one scene's document may hold (docs/format.md \"Limits\"): "
      "split the log into shorter scenes",
      source, what, DocumentLimit());
}

// Reads one line of `in` (without its '\n') into `*line`; false at the end of
// the stream. A line longer than LogLimits::kMaxDocumentBytes is refused
// once that many bytes are read, so a huge line never sits in memory whole.
bool ReadBoundedLine(std::istream& in, std::string* line, const std::string& origin) {
  line->clear();
  bool read = false;  // anything of a line, its '\n' included
  std::array<char, 1 << 16> chunk;
  for (;;) {
    in.get(chunk.data(), chunk.size(), '\n');  // stops before '\n' or when the chunk is full
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n > 0) {
      read = true;
      if (line->size() + n > LogLimits::kMaxDocumentBytes)
        ThrowDocumentTooLarge(origin, "the line");
      line->append(chunk.data(), n);
    }
    if (in.bad() || in.eof()) return read && !in.bad();
    if (in.fail()) in.clear(in.rdstate() & ~std::ios::failbit);  // nothing before the '\n'
    if (in.peek() == '\n') {
      in.ignore(1);
      return true;
    }
  }
}

}  // namespace

Deployment ParseDeploymentJson(std::string_view text, const std::string& source) {
  if (text.size() > LogLimits::kMaxDocumentBytes)
    ThrowDocumentTooLarge(source, fmt::format("the document ({} bytes)", text.size()));
  return SceneFromJson(ParseSceneJsonText(text, source), source);
}

std::string WriteDeploymentJson(const Deployment& d, int indent) {
  ValidateScene(d, "export");
  std::string text = SceneToJson(d).dump(indent);
  if (indent < 0 && text.size() > LogLimits::kMaxDocumentBytes)  // no reader would take it
    ThrowDocumentTooLarge(fmt::format("export: scene \"{}\"", d.scene),
                          fmt::format("its document ({} bytes)", text.size()));
  return text;
}

void WriteDeploymentJsonLine(const Deployment& d, std::ostream& out) {
  out << WriteDeploymentJson(d) << '\n';
  if (!out) ThrowIo("scene \"{}\": writing JSON Lines failed", d.scene);
}

void WriteDeploymentFile(const std::filesystem::path& path, std::span<const Deployment> scenes) {
  const bool single = path.extension() == ".json";
  if (single && scenes.size() != 1)
    ThrowInvalid("{}: a .json file holds exactly one scene, got {} (use .jsonl)", path.string(),
                 scenes.size());
  AtomicFileWriter file(path.string());
  for (const Deployment& d : scenes) {
    if (single) {
      file.stream() << WriteDeploymentJson(d) << '\n';
    } else {
      WriteDeploymentJsonLine(d, file.stream());
    }
  }
  file.Commit();
}

DeploymentFileReader::DeploymentFileReader(const std::filesystem::path& path)
    : path_(path.string()), in_(path, std::ios::binary) {
  if (!in_) ThrowIo("{}: cannot open: {}", path_, std::strerror(errno));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))  // opens, then fails on the first read
    ThrowIo("{}: is a directory, not a file of scenes", path_);
}

bool DeploymentFileReader::Next(Deployment* out) {
  if (layout_ == Layout::kDone || layout_ == Layout::kSingleDocument) return false;
  std::string line;
  while (ReadBoundedLine(in_, &line, fmt::format("{}:{}", path_, line_number_ + 1))) {
    ++line_number_;
    if (IsBlank(line)) continue;
    if (layout_ == Layout::kUnknown) {
      if (Json::accept(line)) {
        layout_ = Layout::kJsonLines;
      } else {
        // One document over many lines: the rest of the file belongs to it.
        layout_ = Layout::kSingleDocument;
        std::error_code ec;
        if (const auto bytes = std::filesystem::file_size(path_, ec);
            !ec && bytes > LogLimits::kMaxDocumentBytes)
          ThrowDocumentTooLarge(path_, fmt::format("the document ({} bytes)", bytes));
        std::ostringstream rest;
        rest << in_.rdbuf();
        std::string text(line_number_ - 1, '\n');  // keep line numbers of parse errors
        text += line;
        text += '\n';
        text += rest.str();
        *out = ParseDeploymentJson(text, path_);
        scene_line_ = line_number_;
        origin_ = path_;
        return true;
      }
    }
    std::string origin = fmt::format("{}:{}", path_, line_number_);
    *out = ParseDeploymentJson(line, origin);
    scene_line_ = line_number_;
    origin_ = std::move(origin);
    return true;
  }
  if (in_.bad()) ThrowIo("{}: read failed after line {}", path_, line_number_);
  if (layout_ == Layout::kUnknown)  // not one scene: surely not what was meant
    ThrowInvalid("{}: no scene in the file ({}): a .json holds one scene, a .jsonl one a line",
                 path_, line_number_ == 0 ? "it is empty" : "only blank lines");
  layout_ = Layout::kDone;
  return false;
}

std::vector<Deployment> ReadDeploymentFile(const std::filesystem::path& path) {
  DeploymentFileReader reader(path);
  std::vector<Deployment> scenes;
  Deployment d;
  while (reader.Next(&d)) scenes.push_back(std::move(d));
  return scenes;
}

}  // namespace hindsight
