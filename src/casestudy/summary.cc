#include "casestudy/summary.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "casestudy/protocol.h"
#include "casestudy/stats.h"
#include "core/error.h"
#include "core/random.h"

namespace hindsight::casestudy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Rows of one model on one group, by scene (sorted), then replicate.
std::map<std::string, std::vector<const SceneRow*>> ByScene(const std::vector<SceneRow>& rows,
                                                            const std::string& model,
                                                            const std::string& group) {
  std::map<std::string, std::vector<const SceneRow*>> out;
  for (const SceneRow& r : rows)
    if (r.model == model && r.group == group) out[r.scene].push_back(&r);
  return out;
}

// The models of a method, in seed order.
std::vector<std::string> ModelsOf(const std::vector<SceneRow>& rows, const std::string& method) {
  std::map<int, std::string> by_seed;
  for (const SceneRow& r : rows)
    if (r.method == method) by_seed.emplace(r.seed, r.model);
  std::vector<std::string> out;
  for (const auto& [seed, model] : by_seed) out.push_back(model);
  return out;
}

bool HasGroup(const std::vector<SceneRow>& rows, const std::string& group) {
  return std::any_of(rows.begin(), rows.end(), [&](const SceneRow& r) { return r.group == group; });
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Mean ± std over the models of `method` of one ModelMeasures field.
template <typename Field>
MeanStd OverSeeds(const std::vector<SceneRow>& rows, const std::vector<std::string>& models,
                  const std::string& group, Field field) {
  std::vector<double> v;
  for (const std::string& m : models) v.push_back(field(MeasureModel(rows, m, group)));
  // NaN severities (no contact for a seed) are left out of the mean.
  std::vector<double> finite;
  for (double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  MeanStd ms = MeanAndStd(finite);
  ms.n = static_cast<int>(v.size());
  return ms;
}

const std::vector<std::string>& Groups() {
  static const std::vector<std::string> g = {"high", "low"};
  return g;
}

}  // namespace

Cell Num(std::string key, double v) {
  Cell c;
  c.key = std::move(key);
  c.number = v;
  return c;
}
Cell Count(std::string key, double n) {
  Cell c = Num(std::move(key), n);
  c.count = true;
  return c;
}
Cell Text(std::string key, std::string v) {
  Cell c;
  c.key = std::move(key);
  c.kind = Cell::Kind::kText;
  c.text = std::move(v);
  return c;
}
Cell Flag(std::string key, bool v) {
  Cell c;
  c.key = std::move(key);
  c.kind = Cell::Kind::kFlag;
  c.flag = v;
  return c;
}
const Cell* Find(const FlatRow& row, const std::string& key) {
  for (const Cell& c : row)
    if (c.key == key) return &c;
  return nullptr;
}

ModelMeasures MeasureModel(const std::vector<SceneRow>& rows, const std::string& model,
                           const std::string& group) {
  const auto by_scene = ByScene(rows, model, group);
  if (by_scene.empty()) ThrowInvalid("case study rows: model \"{}\" has no {} scene", model, group);
  ModelMeasures m;
  std::vector<double> cost, regret, severity;
  double total_cost = 0, total_frames = 0;
  for (const auto& [scene, reps] : by_scene) {
    double c = 0, f = 0, g = 0;
    for (const SceneRow* r : reps) {
      c += r->collision_cost;
      f += r->frames_in_collision;
      g += r->grm_mean;
    }
    const double n = static_cast<double>(reps.size());
    cost.push_back(c / n);
    regret.push_back(g / n);
    if (f > 0) severity.push_back(c / f);
    total_cost += c;
    total_frames += f;
  }
  m.collision_cost = Mean(cost);
  m.regret = Mean(regret);
  m.severity_scene = Mean(severity);
  m.severity_pooled = total_frames > 0 ? total_cost / total_frames : kNaN;
  m.scenes = static_cast<int>(by_scene.size());
  return m;
}

SceneValues MethodSceneValues(const std::vector<SceneRow>& rows, const std::string& method,
                              const std::string& group, const std::string& measure) {
  if (measure != "collision_cost" && measure != "regret")
    ThrowInvalid("measure \"{}\": must be collision_cost or regret", measure);
  const std::vector<std::string> models = ModelsOf(rows, method);
  if (models.empty()) ThrowInvalid("case study rows: no model of method \"{}\"", method);
  std::map<std::string, std::vector<double>> per_scene;  // scene -> per-model means
  std::set<std::string> scenes_first;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const auto by_scene = ByScene(rows, models[i], group);
    std::set<std::string> scenes;
    for (const auto& [scene, reps] : by_scene) {
      double s = 0;
      for (const SceneRow* r : reps) s += measure == "regret" ? r->grm_mean : r->collision_cost;
      per_scene[scene].push_back(s / static_cast<double>(reps.size()));
      scenes.insert(scene);
    }
    if (i == 0) {
      scenes_first = scenes;
    } else if (scenes != scenes_first) {
      ThrowInvalid("case study rows: models \"{}\" and \"{}\" cover different {} scenes", models[0],
                   models[i], group);
    }
  }
  SceneValues out;
  for (const auto& [scene, v] : per_scene) {
    out.scenes.push_back(scene);
    out.values.push_back(Mean(v));
  }
  return out;
}

PaperClosedLoop PaperTable2(const std::string& group, const std::string& method) {
  static const std::map<std::pair<std::string, std::string>, PaperClosedLoop> t = {
      {{"high", kBase}, {10.829, 0.848, 0.034}},  {{"high", kLow}, {7.489, 0.794, 0.019}},
      {{"high", kRandom}, {7.209, 0.743, 0.016}}, {{"high", kHigh}, {3.763, 0.588, 0.016}},
      {{"high", kAll}, {1.176, 0.377, 0.013}},    {{"low", kBase}, {0.411, 0.051, 0.006}},
      {{"low", kLow}, {0.670, 0.354, 0.009}},     {{"low", kRandom}, {0.495, 0.076, 0.006}},
      {{"low", kHigh}, {0.397, 0.062, 0.006}},    {{"low", kAll}, {0.486, 0.060, 0.007}},
  };
  const auto it = t.find({group, method});
  return it == t.end() ? PaperClosedLoop{kNaN, kNaN, kNaN} : it->second;
}

PaperClosedLoop PaperTable3(const std::string& group, const std::string& ablation) {
  static const std::map<std::pair<std::string, std::string>, PaperClosedLoop> t = {
      {{"high", "AvgReg"}, {4.286, 0.690, 0.014}},
      {{"high", "WstReg"}, {4.713, 0.520, 0.020}},
      {{"high", "AvgReg +col,+div"}, {14.505, 0.960, 0.048}},
      {{"high", "AvgReg +div"}, {7.477, 0.654, 0.014}},
      {{"low", "AvgReg"}, {0.347, 0.039, 0.005}},
      {{"low", "WstReg"}, {0.565, 0.093, 0.006}},
      {{"low", "AvgReg +col,+div"}, {0.437, 0.082, 0.006}},
      {{"low", "AvgReg +div"}, {0.366, 0.0578, 0.005}},
  };
  const auto it = t.find({group, ablation});
  return it == t.end() ? PaperClosedLoop{kNaN, kNaN, kNaN} : it->second;
}

std::pair<double, double> PaperTable1(const std::string& method, const std::string& split) {
  static const std::map<std::pair<std::string, std::string>, std::pair<double, double>> t = {
      {{kBase, "source-val"}, {0.371, 1.919}},    {{kBase, "heldout-high"}, {0.639, 2.999}},
      {{kBase, "heldout-low"}, {0.610, 2.375}},   {{kLow, "source-val"}, {0.353, 1.554}},
      {{kLow, "heldout-high"}, {0.386, 2.333}},   {{kLow, "heldout-low"}, {0.386, 1.783}},
      {{kRandom, "source-val"}, {0.315, 1.435}},  {{kRandom, "heldout-high"}, {0.366, 2.100}},
      {{kRandom, "heldout-low"}, {0.382, 1.738}}, {{kHigh, "source-val"}, {0.327, 1.520}},
      {{kHigh, "heldout-high"}, {0.333, 2.014}},  {{kHigh, "heldout-low"}, {0.366, 1.713}},
      {{kAll, "source-val"}, {0.297, 1.381}},     {{kAll, "heldout-high"}, {0.326, 1.973}},
      {{kAll, "heldout-low"}, {0.340, 1.665}},
  };
  const auto it = t.find({method, split});
  return it == t.end() ? std::pair<double, double>{kNaN, kNaN} : it->second;
}

Tables Summarize(const std::vector<SceneRow>& rows, const std::vector<OpenLoopRow>& open_loop,
                 const SummaryOptions& options) {
  Tables t;
  const std::vector<std::string> main_methods = {kBase, kLow, kRandom, kHigh, kHighFlagged, kAll};
  auto has_method = [&](const std::string& m) { return !ModelsOf(rows, m).empty(); };

  // Table 1: open loop, best seed (lowest ADE) and mean ± std over seeds.
  for (const std::string& method : main_methods) {
    for (const std::string split : {"source-val", "heldout-high", "heldout-low"}) {
      std::vector<const OpenLoopRow*> r;
      for (const OpenLoopRow& o : open_loop)
        if (o.method == method && o.split == split) r.push_back(&o);
      if (r.empty()) continue;
      const OpenLoopRow* best = r.front();
      const OpenLoopRow* best_min = r.front();
      std::vector<double> ade, fde, min_ade, min_fde;
      for (const OpenLoopRow* o : r) {
        if (o->ade_m < best->ade_m) best = o;
        if (o->min_ade_m < best_min->min_ade_m) best_min = o;
        ade.push_back(o->ade_m);
        fde.push_back(o->fde_m);
        min_ade.push_back(o->min_ade_m);
        min_fde.push_back(o->min_fde_m);
      }
      const MeanStd a = MeanAndStd(ade), f = MeanAndStd(fde);
      const MeanStd ma = MeanAndStd(min_ade), mf = MeanAndStd(min_fde);
      const auto [pa, pf] = PaperTable1(method, split);
      t.table1.push_back(
          {Text("method", method), Text("split", split),
           Count("seeds", static_cast<double>(r.size())), Num("best_ade_m", best->ade_m),
           Num("best_fde_m", best->fde_m), Num("mean_ade_m", a.mean), Num("std_ade_m", a.std),
           Num("mean_fde_m", f.mean), Num("std_fde_m", f.std),
           Num("best_min_ade_m", best_min->min_ade_m), Num("best_min_fde_m", best_min->min_fde_m),
           Num("mean_min_ade_m", ma.mean), Num("std_min_ade_m", ma.std),
           Num("mean_min_fde_m", mf.mean), Num("std_min_fde_m", mf.std), Num("paper_ade_m", pa),
           Num("paper_fde_m", pf)});
    }
  }

  // Table 2: closed loop per group.
  auto closed_loop_row = [&](const std::string& group, const std::vector<std::string>& models,
                             const ModelMeasures& base) {
    const MeanStd c =
        OverSeeds(rows, models, group, [](const ModelMeasures& m) { return m.collision_cost; });
    const MeanStd sp =
        OverSeeds(rows, models, group, [](const ModelMeasures& m) { return m.severity_pooled; });
    const MeanStd ss =
        OverSeeds(rows, models, group, [](const ModelMeasures& m) { return m.severity_scene; });
    const MeanStd g =
        OverSeeds(rows, models, group, [](const ModelMeasures& m) { return m.regret; });
    return FlatRow{Count("seeds", static_cast<double>(models.size())),
                   Count("scenes", MeasureModel(rows, models.front(), group).scenes),
                   Num("collision_cost_mean", c.mean),
                   Num("collision_cost_std", c.std),
                   Num("severity_pooled_mean", sp.mean),
                   Num("severity_pooled_std", sp.std),
                   Num("severity_scene_mean", ss.mean),
                   Num("severity_scene_std", ss.std),
                   Num("regret_mean", g.mean),
                   Num("regret_std", g.std),
                   Num("collision_cost_change_pct", PercentChange(c.mean, base.collision_cost)),
                   Num("regret_change_pct", PercentChange(g.mean, base.regret))};
  };
  auto with_front = [](FlatRow front, const FlatRow& rest) {
    front.insert(front.end(), rest.begin(), rest.end());
    return front;
  };
  for (const std::string& group : Groups()) {
    if (!HasGroup(rows, group) || !has_method(kBase)) continue;
    const ModelMeasures base = MeasureModel(rows, ModelsOf(rows, kBase).front(), group);
    for (const std::string& method : main_methods) {
      if (!has_method(method)) continue;
      const PaperClosedLoop p = PaperTable2(group, method);
      FlatRow row = with_front({Text("group", group), Text("method", method)},
                               closed_loop_row(group, ModelsOf(rows, method), base));
      row.push_back(Num("paper_collision_cost", p.collision_cost));
      row.push_back(Num("paper_severity", p.severity));
      row.push_back(Num("paper_regret", p.regret));
      t.table2.push_back(std::move(row));
    }
    // Table 3: the ablations, one seed each (AvgReg = High-FT's seed 1).
    const std::vector<std::pair<std::string, std::string>> ablations = {
        {"AvgReg", kHigh},
        {"WstReg", kWst},
        {"AvgReg +col,+div", kHighColDiv},
        {"AvgReg +div", kHighDiv}};
    for (const auto& [name, method] : ablations) {
      const std::vector<std::string> models = ModelsOf(rows, method);
      if (models.empty()) continue;
      const PaperClosedLoop p = PaperTable3(group, name);
      FlatRow row =
          with_front({Text("group", group), Text("ablation", name), Text("model", models.front())},
                     closed_loop_row(group, {models.front()}, base));
      row.push_back(Num("paper_collision_cost", p.collision_cost));
      row.push_back(Num("paper_severity", p.severity));
      row.push_back(Num("paper_regret", p.regret));
      t.table3.push_back(std::move(row));
    }
  }

  // Contrasts: every method against the base, and High against Random, per
  // group and measure, bootstrapped over scenes.
  std::uint64_t stream = 0;
  auto contrast = [&](const std::string& group, const std::string& measure, const std::string& a,
                      const std::string& b) {
    const SceneValues va = MethodSceneValues(rows, a, group, measure);
    const SceneValues vb = MethodSceneValues(rows, b, group, measure);
    if (va.scenes != vb.scenes)
      ThrowInvalid("case study rows: {} and {} cover different {} scenes", a, b, group);
    const BootstrapCi ci = PairedBootstrapMeanDiff(
        va.values, vb.values, options.bootstrap_resamples, DeriveSeed(options.seed, ++stream));
    t.contrasts.push_back(
        {Text("group", group), Text("measure", measure), Text("a", a), Text("b", b),
         Num("estimate", ci.estimate), Num("ci_low", ci.low), Num("ci_high", ci.high),
         Count("distinct_outcomes", ci.distinct_outcomes), Flag("testable", ci.testable),
         Count("scenes", static_cast<double>(va.scenes.size()))});
  };
  for (const std::string& group : Groups()) {
    if (!HasGroup(rows, group) || !has_method(kBase)) continue;
    for (const std::string measure : {"collision_cost", "regret"}) {
      for (const std::string& method : main_methods)
        if (method != kBase && has_method(method)) contrast(group, measure, method, kBase);
      if (has_method(kHigh) && has_method(kRandom)) contrast(group, measure, kHigh, kRandom);
    }
  }

  // The one-sided tests: does High-FT lower a measure more than Random-FT
  // (and than the base) on the held-out scenes?
  auto test = [&](const std::string& group, const std::string& measure, const std::string& a,
                  const std::string& b, const std::string& name) {
    const SceneValues va = MethodSceneValues(rows, a, group, measure);
    const SceneValues vb = MethodSceneValues(rows, b, group, measure);
    std::vector<double> d(va.values.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = va.values[i] - vb.values[i];
    const PermutationTest p = SignFlipTestLess(d, DeriveSeed(options.seed, ++stream));
    t.tests.push_back({Text("name", name), Text("group", group), Text("measure", measure),
                       Text("a", a), Text("b", b), Num("statistic", p.statistic),
                       Num("p_value", p.p_value), Num("min_p", p.min_p), Flag("exact", p.exact),
                       Count("scenes", p.n)});
  };
  if (has_method(kHigh) && has_method(kRandom) && has_method(kBase)) {
    for (const std::string& group : Groups()) {
      if (!HasGroup(rows, group)) continue;
      const std::string where = group == "high" ? "high-regret" : "low-regret";
      test(group, "collision_cost", kHigh, kRandom,
           fmt::format("High-FT lowers collision cost on held-out {} scenes more than Random-FT",
                       where));
      test(group, "regret", kHigh, kRandom,
           fmt::format("High-FT lowers regret on held-out {} scenes more than Random-FT", where));
      test(group, "collision_cost", kHigh, kBase,
           fmt::format("High-FT lowers collision cost on held-out {} scenes against the base",
                       where));
    }
  }

  // Dose-response on the held-out high scenes.
  if (HasGroup(rows, "high") && has_method(kBase)) {
    t.dose_base = MeasureModel(rows, ModelsOf(rows, kBase).front(), "high").collision_cost;
    for (int d : options.dose) {
      const std::string method = d == 0                  ? kRandom
                                 : d == options.set_size ? kHigh
                                                         : DoseMethod(d, options.set_size);
      const std::vector<std::string> models = ModelsOf(rows, method);
      if (models.empty()) continue;
      const MeanStd c =
          OverSeeds(rows, models, "high", [](const ModelMeasures& m) { return m.collision_cost; });
      const MeanStd g =
          OverSeeds(rows, models, "high", [](const ModelMeasures& m) { return m.regret; });
      t.dose_response.push_back(
          {Count("high_scenes", d), Text("method", method),
           Count("seeds", static_cast<double>(models.size())), Num("collision_cost_mean", c.mean),
           Num("collision_cost_std", c.std), Num("regret_mean", g.mean), Num("regret_std", g.std)});
    }
  }
  return t;
}

}  // namespace hindsight::casestudy
