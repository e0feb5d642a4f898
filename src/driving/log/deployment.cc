#include "driving/log/deployment.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <unordered_set>

#include "core/error.h"
#include "storage/field_error.h"

namespace hindsight {

int Deployment::ego_index() const {
  for (int i = 0; i < static_cast<int>(agents.size()); ++i)
    if (agents[i].is_ego) return i;
  return -1;
}

int Deployment::FindAgent(const std::string& id) const {
  for (int i = 0; i < static_cast<int>(agents.size()); ++i)
    if (agents[i].id == id) return i;
  return -1;
}

bool IsUtf8(std::string_view text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  while (p < end) {
    const unsigned char c = *p;
    int extra = 0;
    std::uint32_t code = 0, min = 0;
    if (c < 0x80) {
      ++p;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, code = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, code = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, code = c & 0x07, min = 0x10000;
    } else {
      return false;  // a continuation byte first, or 0xF8..0xFF
    }
    if (end - p <= extra) return false;
    for (int i = 1; i <= extra; ++i) {
      if ((p[i] & 0xC0) != 0x80) return false;
      code = (code << 6) | (p[i] & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    p += extra + 1;
  }
  return true;
}

std::string FieldErrorMessage(const std::string& source, const std::string& scene,
                              const std::string& field, const std::string& value,
                              const std::string& rule) {
  return FieldError(source, scene.empty() ? "" : fmt::format("scene \"{}\"", scene), field, value,
                    rule);
}

namespace {

// Throws the first broken rule of one scene; keeps source and scene id so the
// checks below read as one line each.
class Checker {
 public:
  Checker(const Deployment& d, const std::string& source) : d_(d), source_(source) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& value,
                         std::string_view rule) const {
    throw InvalidInput(FieldErrorMessage(source_, d_.scene, field, value, std::string(rule)));
  }

  void Finite(const std::string& field, double v) const {
    if (!std::isfinite(v)) Fail(field, fmt::format("{}", v), "must be a finite number");
  }
  void Positive(const std::string& field, double v) const {
    Finite(field, v);
    if (!(v > 0.0)) Fail(field, fmt::format("{}", v), "must be > 0");
  }
  // Finite and |v| <= bound.
  void Bounded(const std::string& field, double v, double bound) const {
    Finite(field, v);
    if (!(std::abs(v) <= bound))
      Fail(field, fmt::format("{}", v), fmt::format("must be within ±{:g}", bound));
  }
  void Size(const std::string& field, double v) const {
    Positive(field, v);
    if (!(v <= LogLimits::kMaxSizeM))
      Fail(field, fmt::format("{}", v), fmt::format("must be <= {:g} m", LogLimits::kMaxSizeM));
  }
  static bool InBounds(const State& s) {
    using L = LogLimits;
    return std::abs(s.x_m) <= L::kMaxCoordinateM && std::abs(s.y_m) <= L::kMaxCoordinateM &&
           std::abs(s.heading_rad) <= L::kMaxHeadingRad && std::abs(s.speed_mps) <= L::kMaxSpeedMps;
  }
  static bool InBounds(const Point2& p) {
    return std::abs(p.x_m) <= LogLimits::kMaxCoordinateM &&
           std::abs(p.y_m) <= LogLimits::kMaxCoordinateM;
  }
  // Whether every row is InBounds: one pass without early exit or branches
  // (it vectorises; these are the bulk of a scene), the failing row found
  // only when there is one.
  static bool AllInBounds(std::span<const State> rows) {
    using L = LogLimits;
    bool ok = true;
    for (const State& s : rows)
      ok &= (std::abs(s.x_m) <= L::kMaxCoordinateM) & (std::abs(s.y_m) <= L::kMaxCoordinateM) &
            (std::abs(s.heading_rad) <= L::kMaxHeadingRad) &
            (std::abs(s.speed_mps) <= L::kMaxSpeedMps);
    return ok;
  }
  static bool AllInBounds(std::span<const Point2> points) {
    bool ok = true;
    for (const Point2& p : points)
      ok &= (std::abs(p.x_m) <= LogLimits::kMaxCoordinateM) &
            (std::abs(p.y_m) <= LogLimits::kMaxCoordinateM);
    return ok;
  }
  static constexpr std::string_view kStateBounds =
      "must be 4 finite numbers: |x|, |y| <= 1e+07 m, |heading| <= 1e+06 rad, |speed| <= 1000 m/s";
  static constexpr std::string_view kPointBounds = "must be 2 finite numbers: |x|, |y| <= 1e+07 m";
  // The field path is formatted only on failure: these run once per row of
  // every array, on every scene read from a store. (A comparison with a
  // bound is false for NaN: InBounds is also the finiteness check.)
  template <typename Field>
  void FiniteState(const Field& field, const State& s) const {
    if (InBounds(s)) return;
    Fail(field(), fmt::format("[{}, {}, {}, {}]", s.x_m, s.y_m, s.heading_rad, s.speed_mps),
         kStateBounds);
  }
  template <typename Field>
  void FinitePoint(const Field& field, const Point2& p) const {
    if (InBounds(p)) return;
    Fail(field(), fmt::format("[{}, {}]", p.x_m, p.y_m), kPointBounds);
  }

  // Every string of a log is text (a store's could be any bytes).
  void Text(const std::string& field, const std::string& value) const {
    if (!IsUtf8(value)) Fail(field, "<bytes that are not UTF-8>", "must be UTF-8 text");
  }
  // Names and ids are printable text: they are keys of the log, appear in
  // field paths and messages, and reach other code (the reward registry).
  void Name(const std::string& field, const std::string& value) const {
    Text(field, value);
    if (HasControlCharacter(value))
      Fail(field, fmt::format("{:?}", value),
           "must not contain control characters (line breaks, tabs)");
  }

  void Run() const {
    if (!IsUtf8(d_.scene))
      throw InvalidInput(FieldErrorMessage(source_, "", "scene", "<bytes that are not UTF-8>",
                                           "must be UTF-8 text"));
    if (d_.scene.empty()) Fail("scene", "\"\"", "must be a non-empty string");
    if (HasControlCharacter(d_.scene))  // quoted escaped, without a prefix
      throw InvalidInput(FieldErrorMessage(
          source_, "", "scene", fmt::format("{:?}", d_.scene),
          "must not contain control characters (line breaks, tabs): it is a key of every "
          "table"));
    Positive("dt_s", d_.dt_s);
    if (!(d_.dt_s >= LogLimits::kMinDtS && d_.dt_s <= LogLimits::kMaxDtS))
      Fail("dt_s", fmt::format("{}", d_.dt_s),
           fmt::format("must be in [{:g}, {:g}] s", LogLimits::kMinDtS, LogLimits::kMaxDtS));
    CheckMap();
    CheckAgents();
    CheckReward();
    CheckExtras();
    for (std::size_t r = 0; r < d_.replans.size(); ++r) CheckReplan(r);
  }

 private:
  void CheckLaneRef(const std::string& field, const std::string& id) const {
    if (d_.map.FindLane(id) < 0) Fail(field, Quote(id), "no lane with this id in map.lanes");
  }

  static std::string Quote(const std::string& s) { return fmt::format("\"{}\"", s); }

  void CheckMap() const {
    std::unordered_set<std::string> ids;
    for (std::size_t i = 0; i < d_.map.lanes.size(); ++i) {
      const std::string& id = d_.map.lanes[i].id;
      const std::string f = fmt::format("map.lanes[{}].id", i);
      if (id.empty()) Fail(f, "\"\"", "must be a non-empty string");
      Name(f, id);
      if (!ids.insert(id).second) Fail(f, Quote(id), "duplicate lane id");
    }
    for (std::size_t i = 0; i < d_.map.lanes.size(); ++i) {
      const Lane& lane = d_.map.lanes[i];
      const std::string f = fmt::format("map.lanes[{}]", i);
      if (lane.centerline.empty()) Fail(f + ".centerline", "[]", "must have at least 1 point");
      for (std::size_t p = 0; p < lane.centerline.size(); ++p)
        FinitePoint([&] { return fmt::format("{}.centerline[{}]", f, p); }, lane.centerline[p]);
      Size(f + ".width_m", lane.width_m);
      if (lane.left) CheckLaneRef(f + ".left", *lane.left);
      if (lane.right) CheckLaneRef(f + ".right", *lane.right);
      for (std::size_t s = 0; s < lane.successors.size(); ++s)
        CheckLaneRef(fmt::format("{}.successors[{}]", f, s), lane.successors[s]);
      if (lane.speed_limit_mps) {
        Positive(f + ".speed_limit_mps", *lane.speed_limit_mps);
        Bounded(f + ".speed_limit_mps", *lane.speed_limit_mps, LogLimits::kMaxSpeedMps);
      }
    }
  }

  void CheckAgents() const {
    if (d_.agents.size() > LogLimits::kMaxAgents)
      Fail("agents", fmt::format("[{} agents]", d_.agents.size()),
           fmt::format("at most {} agents a scene", LogLimits::kMaxAgents));
    std::unordered_set<std::string> ids;
    int num_ego = 0;
    for (std::size_t i = 0; i < d_.agents.size(); ++i) {
      const Agent& a = d_.agents[i];
      const std::string f = fmt::format("agents[{}]", i);
      if (a.id.empty()) Fail(f + ".id", "\"\"", "must be a non-empty string");
      Name(f + ".id", a.id);
      Name(f + ".type", a.type);
      if (!ids.insert(a.id).second) Fail(f + ".id", Quote(a.id), "duplicate agent id");
      Size(f + ".length_m", a.size.length_m);
      Size(f + ".width_m", a.size.width_m);
      if (a.is_ego) ++num_ego;
      // A broken mask is a programming error of whoever built the model, but
      // it comes from outside this module, so it is reported, not aborted on.
      if (a.observed.size() != a.rows.size())
        Fail("states." + a.id,
             fmt::format("{} rows, {} mask entries", a.rows.size(), a.observed.size()),
             "the observed mask must have one entry per row");
      for (std::size_t r = 0; r < a.rows.size(); ++r)
        if (a.observed[r])
          FiniteState([&] { return fmt::format("states.{}[{}]", a.id, r); }, a.rows[r]);
    }
    if (num_ego != 1)
      Fail("agents[].ego", fmt::format("true for {} agents", num_ego),
           "exactly one agent must have \"ego\": true");
  }

  void CheckReward() const {
    if (d_.reward.name.empty()) Fail("reward.name", "\"\"", "must be a non-empty string");
    Name("reward.name", d_.reward.name);
    std::unordered_set<std::string> names;
    for (std::size_t i = 0; i < d_.reward.params.size(); ++i)
      Name(fmt::format("reward.params (name {})", i), d_.reward.params[i].first);
    for (const auto& [name, value] : d_.reward.params) {
      if (!names.insert(name).second)
        Fail("reward.params." + name, fmt::format("{}", value), "duplicate parameter");
      Bounded("reward.params." + name, value, LogLimits::kMaxRewardParam);
    }
  }

  void CheckExtras() const {
    std::unordered_set<std::string> names;
    for (const auto& [name, value] : d_.closed_loop) {
      if (name.empty()) Fail("closed_loop", "\"\"", "measure names must be non-empty");
      Name("closed_loop (a name)", name);
      if (!names.insert(name).second)
        Fail("closed_loop." + name, fmt::format("{}", value), "duplicate measure");
      Finite("closed_loop." + name, value);
    }
    names.clear();
    for (const auto& [key, value] : d_.provenance) {
      if (key.empty()) Fail("provenance", "\"\"", "keys must be non-empty");
      Name("provenance (a key)", key);
      Text("provenance." + key, value);
      if (!names.insert(key).second)
        Fail("provenance." + key, fmt::format("\"{}\"", value), "duplicate key");
    }
  }

  void CheckReplan(std::size_t r) const {
    const Replan& rp = d_.replans[r];
    const std::string f = fmt::format("replans[{}]", r);
    const Agent& ego = d_.agents[d_.ego_index()];
    if (rp.step < 0) Fail(f + ".step", fmt::format("{}", rp.step), "must be >= 0");
    if (static_cast<std::size_t>(rp.step) >= ego.num_rows())
      Fail(f + ".step", fmt::format("{}", rp.step),
           fmt::format("must be < {} (the number of state rows of the ego \"{}\")", ego.num_rows(),
                       ego.id));
    if (!ego.ObservedAt(rp.step))
      Fail(fmt::format("states.{}[{}]", ego.id, rp.step), "null",
           fmt::format("the ego must be observed at every replan step ({}.step = {})", f, rp.step));
    if (rp.num_candidates < 1)
      Fail(f + ".candidates", fmt::format("{} candidates", rp.num_candidates),
           "must have at least 1 candidate");
    if (rp.horizon < 1)
      Fail(f + ".candidates[0]", fmt::format("{} rows", rp.horizon),
           "every candidate must have H >= 1 rows");
    const std::size_t kh = static_cast<std::size_t>(rp.num_candidates) * rp.horizon;
    if (rp.candidates.size() != kh)
      Fail(f + ".candidates", fmt::format("{} rows", rp.candidates.size()),
           fmt::format("must hold K x H = {} x {} rows", rp.num_candidates, rp.horizon));
    if (!AllInBounds(rp.candidates))
      for (std::size_t i = 0; i < kh; ++i)
        FiniteState(
            [&] { return fmt::format("{}.candidates[{}][{}]", f, i / rp.horizon, i % rp.horizon); },
            rp.candidates[i]);
    if (rp.executed < 0 || rp.executed >= rp.num_candidates)
      Fail(f + ".executed", fmt::format("{}", rp.executed),
           fmt::format("must be in [0, {}) (the number of candidates)", rp.num_candidates));
    int previous_agent = -1;
    for (const HumanPrediction& p : rp.predictions) {
      if (p.agent < 0 || p.agent >= static_cast<int>(d_.agents.size()))
        Fail(f + ".predictions", fmt::format("agent index {}", p.agent), "no such agent");
      const Agent& a = d_.agents[p.agent];
      const std::string pf = f + ".predictions." + a.id;
      if (a.is_ego) Fail(pf, "{...}", "the ego has no predictions (they are for humans)");
      if (p.agent <= previous_agent)
        Fail(pf, "{...}", "predictions must be unique per agent and in the order of agents");
      previous_agent = p.agent;
      if (p.num_modes < 1)
        Fail(pf + ".modes", fmt::format("{} modes", p.num_modes), "must have at least 1 mode");
      if (p.horizon != rp.horizon)
        Fail(pf + ".modes[0]", fmt::format("{} rows", p.horizon),
             fmt::format("every mode must have H = {} rows (the candidates' horizon)", rp.horizon));
      if (p.probs.size() != static_cast<std::size_t>(p.num_modes))
        Fail(pf + ".probs", fmt::format("{} values", p.probs.size()),
             fmt::format("must have one probability per mode ({} modes)", p.num_modes));
      if (p.modes.size() != static_cast<std::size_t>(p.num_modes) * p.horizon)
        Fail(pf + ".modes", fmt::format("{} rows", p.modes.size()),
             fmt::format("must hold {} x {} rows", p.num_modes, p.horizon));
      for (std::size_t m = 0; m < p.probs.size(); ++m) {
        if (std::isfinite(p.probs[m]) && p.probs[m] >= 0.0) continue;
        const std::string field = fmt::format("{}.probs[{}]", pf, m);
        Finite(field, p.probs[m]);
        Fail(field, fmt::format("{}", p.probs[m]), "must be >= 0");
      }
      if (!AllInBounds(p.modes))
        for (std::size_t i = 0; i < p.modes.size(); ++i)
          FinitePoint(
              [&] { return fmt::format("{}.modes[{}][{}]", pf, i / p.horizon, i % p.horizon); },
              p.modes[i]);
    }
    if (rp.predicted_rewards)
      for (std::size_t i = 0; i < rp.predicted_rewards->size(); ++i)
        if (!(std::abs((*rp.predicted_rewards)[i]) <= LogLimits::kMaxPredictedReward))
          Bounded(fmt::format("{}.predicted_rewards[{}]", f, i), (*rp.predicted_rewards)[i],
                  LogLimits::kMaxPredictedReward);
  }

  const Deployment& d_;
  const std::string& source_;
};

}  // namespace

void ValidateDeployment(const Deployment& d, const std::string& source) {
  Checker(d, source).Run();
}

}  // namespace hindsight
