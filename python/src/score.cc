// Scoring from Python (docs/python.md): `hindsight score` over stores, files
// or Scene objects with the GIL released, its tables as dicts of NumPy
// columns, and `mine` / `compare` / score files over such dicts. The numbers
// are the CLI's: the same ScoreScenes, MineTable, BuildFailureSets.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/io/scene_sources.h"
#include "driving/io/score_files.h"
#include "driving/scoring/scorer.h"
#include "metrics/failure_sets.h"
#include "metrics/score_table.h"
#include "python/src/common.h"

namespace hindsight::python {
namespace {

// Scenes already in memory (Scene objects), scored like a store's.
class SceneListSource : public SceneSource {
 public:
  explicit SceneListSource(std::vector<Scene> scenes) : scenes_(std::move(scenes)) {
    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < scenes_.size(); ++i) {
      const auto [it, inserted] = seen.emplace(scenes_[i].d->scene, i);
      if (!inserted)
        ThrowInvalid(
            "scenes[{}]: scene \"{}\" is already scenes[{}]: scene ids must be unique "
            "across inputs",
            i, scenes_[i].d->scene, it->second);
    }
  }
  std::size_t size() const override { return scenes_.size(); }
  std::string name() const override { return "<scenes>"; }
  std::string Origin(std::size_t index) const override { return scenes_[index].origin; }
  Deployment Load(std::size_t index, int) override { return *scenes_[index].d; }

 private:
  std::vector<Scene> scenes_;
};

// What `inputs` names: paths (str, os.PathLike, Store) or Scene objects, one
// or a list of them; the two kinds are not mixed.
std::unique_ptr<SceneSource> OpenInputs(py::handle inputs) {
  std::vector<py::object> items;
  const bool one = PyUnicode_Check(inputs.ptr()) || py::isinstance<Scene>(inputs) ||
                   !py::isinstance<py::iterable>(inputs) || py::hasattr(inputs, "__fspath__") ||
                   py::hasattr(inputs, "ids");
  if (one) {
    items.push_back(py::reinterpret_borrow<py::object>(inputs));
  } else {
    for (py::handle h : inputs) items.push_back(py::reinterpret_borrow<py::object>(h));
  }
  std::vector<Scene> scenes;
  std::vector<std::string> paths;
  const py::object fspath = py::module_::import("os").attr("fspath");
  for (const py::object& item : items) {
    if (py::isinstance<Scene>(item)) {
      scenes.push_back(item.cast<Scene>());
    } else if (py::hasattr(item, "ids") && py::hasattr(item, "path")) {  // a Store
      paths.push_back(item.attr("path").cast<std::string>());
    } else if (PyUnicode_Check(item.ptr()) || py::hasattr(item, "__fspath__")) {
      paths.push_back(fspath(item).cast<std::string>());
    } else {
      throw py::type_error(fmt::format(
          "inputs: expected paths of stores / JSON files, Store or Scene objects, got a {}",
          py::str(py::type::of(item).attr("__name__")).cast<std::string>()));
    }
  }
  if (!scenes.empty() && !paths.empty())
    throw py::type_error("inputs: give paths (or stores) or Scene objects, not both");
  if (!scenes.empty()) return std::make_unique<SceneListSource>(std::move(scenes));
  if (paths.empty()) ThrowInvalid("inputs: nothing to score (no path and no scene)");
  py::gil_scoped_release release;
  return OpenSceneSource(paths);
}

RewardPrecision ParsePrecision(const std::string& name) {
  if (name == "float32") return RewardPrecision::kFloat32;
  if (name == "float64" || name == "exact") return RewardPrecision::kFloat64;
  if (name == "reference") return RewardPrecision::kReference;
  ThrowInvalid(
      "precision = \"{}\": must be \"float32\" (the default), \"float64\" (the CLI's "
      "--exact) or \"reference\"",
      name);
}

py::array ObjectColumn(const std::vector<std::string>& values) {
  py::array out(py::dtype("O"), {static_cast<py::ssize_t>(values.size())}, {});
  auto* cells = static_cast<PyObject**>(out.mutable_data());
  for (std::size_t i = 0; i < values.size(); ++i) {
    PyObject* s = PyUnicode_DecodeUTF8(values[i].data(), static_cast<py::ssize_t>(values[i].size()),
                                       "surrogateescape");
    if (s == nullptr) throw py::error_already_set();
    Py_XDECREF(cells[i]);
    cells[i] = s;
  }
  return out;
}

// Column c of a row-major [rows, columns] block.
py::array_t<double> Column(const std::vector<double>& values, std::size_t rows, std::size_t columns,
                           std::size_t c) {
  py::array_t<double> out(static_cast<py::ssize_t>(rows));
  for (std::size_t r = 0; r < rows; ++r) out.mutable_data()[r] = values[r * columns + c];
  return out;
}

template <typename T>
py::array_t<T> IntColumn(const std::vector<T>& values) {
  py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::dict ParamsDict(const ScoreParams& p) {
  py::dict out;
  out["beta"] = p.beta;
  out["min_k"] = p.min_k;
  out["trfd_p"] = p.trfd_p;
  out["metrics"] = p.metrics;
  out["source"] = p.source;
  return out;
}

ScoreParams ParamsOf(py::handle table) {
  ScoreParams p;
  if (!py::hasattr(table, "params")) return p;
  const py::object params = table.attr("params");
  if (params.is_none()) return p;
  const py::dict d(params);
  if (d.contains("beta")) p.beta = d["beta"].cast<double>();
  if (d.contains("min_k")) p.min_k = d["min_k"].cast<int>();
  if (d.contains("trfd_p")) p.trfd_p = d["trfd_p"].cast<double>();
  if (d.contains("metrics")) p.metrics = d["metrics"].cast<std::string>();
  if (d.contains("source")) p.source = d["source"].cast<std::string>();
  return p;
}

py::dict ScoreColumns(const ScoreTable& t) {
  py::dict out;
  out["scene"] = ObjectColumn(t.scenes);
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    out[py::str(t.columns[c])] = Column(t.values, t.scenes.size(), t.columns.size(), c);
  return out;
}

py::dict StepColumns(const StepTable& t) {
  py::dict out;
  out["scene"] = ObjectColumn(t.scenes);
  out["replan"] = IntColumn(std::vector<std::int64_t>(t.replan.begin(), t.replan.end()));
  out["step"] = IntColumn(t.step);
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    out[py::str(t.columns[c])] = Column(t.values, t.scenes.size(), t.columns.size(), c);
  return out;
}

// The columns of a table given as a mapping of 1-D columns (a score dict,
// a pandas DataFrame): `keys` in order, each as float64 [n].
struct Columns {
  std::vector<std::string> names;
  std::vector<py::array_t<double, py::array::c_style>> values;
  std::vector<std::string> scenes;
};

Columns ColumnsOf(py::handle table, const std::vector<std::string>& key_columns) {
  if (!py::hasattr(table, "keys"))
    throw py::type_error("table: expected a dict of columns (what score() returns)");
  Columns out;
  bool has_scene = false;
  const py::object np_asarray = py::module_::import("numpy").attr("asarray");
  py::ssize_t rows = -1;
  for (py::handle key : table.attr("keys")()) {
    const std::string name = py::str(key).cast<std::string>();
    const py::object column = table.attr("__getitem__")(key);
    if (name == "scene") {
      has_scene = true;
      for (py::handle s : np_asarray(column, "O"))
        out.scenes.push_back(py::str(s).cast<std::string>());
      if (rows >= 0 && static_cast<py::ssize_t>(out.scenes.size()) != rows)
        ThrowInvalid("table: column scene has {} rows, the columns before it {}", out.scenes.size(),
                     rows);
      rows = static_cast<py::ssize_t>(out.scenes.size());
      continue;
    }
    if (std::find(key_columns.begin(), key_columns.end(), name) != key_columns.end()) continue;
    auto values = AsFloat64(column, "table column " + name, {1}, {}, "a 1-D column of numbers");
    if (rows >= 0 && values.shape(0) != rows)
      ThrowInvalid("table: column {} has {} rows, the columns before it {}", name, values.shape(0),
                   rows);
    rows = values.shape(0);
    out.names.push_back(name);
    out.values.push_back(std::move(values));
  }
  if (!has_scene) ThrowInvalid("table: no column \"scene\" (the scene ids)");
  return out;
}

ScoreTable TableOf(py::handle table) {
  const Columns c = ColumnsOf(table, {});
  ScoreTable t;
  t.params = ParamsOf(table);
  t.columns = c.names;
  t.scenes = c.scenes;
  t.values.resize(c.scenes.size() * c.names.size());
  for (std::size_t j = 0; j < c.names.size(); ++j)
    for (std::size_t i = 0; i < c.scenes.size(); ++i)
      t.values[i * c.names.size() + j] = c.values[j].data()[i];
  return t;
}

TopSpec TopOf(py::handle top) {
  if (PyBool_Check(top.ptr()))
    throw py::type_error("top: expected a fraction in (0, 1) or a count >= 1, got a bool");
  if (PyUnicode_Check(top.ptr())) return TopSpec::Parse(top.cast<std::string>());
  if (PyIndex_Check(top.ptr())) {
    const long long n = py::int_(py::reinterpret_borrow<py::object>(top)).cast<long long>();
    if (n < 1) ThrowInvalid("top = {}: a count must be >= 1", n);
    return TopSpec::Count(static_cast<std::size_t>(n));
  }
  const double f = py::float_(py::reinterpret_borrow<py::object>(top)).cast<double>();
  if (!(f > 0 && f < 1))
    ThrowInvalid("top = {}: a fraction must be in (0, 1) (or give an integer count >= 1)", f);
  return TopSpec::Fraction(f);
}

std::string MetricList(py::handle metrics) {
  if (PyUnicode_Check(metrics.ptr())) return metrics.cast<std::string>();
  std::vector<std::string> names;
  for (py::handle m : metrics) names.push_back(py::str(m).cast<std::string>());
  return fmt::format("{}", fmt::join(names, ","));
}

py::tuple Score(py::handle inputs, py::handle metrics, double beta, int min_k, double trfd_p,
                const std::string& precision, bool closed_loop, int threads, bool steps) {
  ScoreOptions options;
  options.metrics = MetricSet::Parse(MetricList(metrics));
  options.beta = beta;
  options.min_k = min_k;
  options.trfd_p = trfd_p;
  options.precision = ParsePrecision(precision);
  options.closed_loop = closed_loop;
  options.threads = threads;
  options.keep_steps = steps;
  if (const std::string why = options.Validate(); !why.empty()) ThrowInvalid("score: {}", why);
  std::unique_ptr<SceneSource> source = OpenInputs(inputs);
  ScoreTable table;
  StepTable step_table;
  ScoreSummary s;
  {
    py::gil_scoped_release release;
    s = ScoreScenes(*source, options, &table, steps ? &step_table : nullptr, nullptr);
  }
  py::dict summary;
  summary["scenes"] = s.scenes;
  summary["evaluations"] = s.evaluations;
  summary["seconds"] = s.seconds;
  summary["threads"] = s.threads;
  summary["precision"] = RewardPrecisionName(options.precision);
  return py::make_tuple(ScoreColumns(table), ParamsDict(table.params), summary,
                        steps ? py::object(StepColumns(step_table)) : py::none());
}

py::tuple Mine(py::handle table, const std::string& metric, py::handle top,
               const std::string& aggregate) {
  const TopSpec spec = TopOf(top);
  const Aggregate agg = ParseAggregate(aggregate);
  const ScoreTable t = TableOf(table);
  const MineResult mined = MineTable(t, metric, spec, agg);
  std::vector<std::int64_t> rank, index;
  std::vector<std::string> scenes;
  py::array_t<double> score(static_cast<py::ssize_t>(mined.scenes.size()));
  for (std::size_t r = 0; r < mined.scenes.size(); ++r) {
    rank.push_back(static_cast<std::int64_t>(r) + 1);
    index.push_back(static_cast<std::int64_t>(mined.scenes[r].index));
    scenes.push_back(t.scenes[mined.scenes[r].index]);
    score.mutable_data()[r] = mined.scenes[r].score;
  }
  py::dict columns;
  columns["rank"] = IntColumn(rank);
  columns["scene"] = ObjectColumn(scenes);
  columns["index"] = IntColumn(index);
  columns["score"] = score;
  py::dict summary;
  summary["metric"] = metric;
  summary["column"] = mined.column;
  summary["num_scored"] = mined.num_scored;
  summary["aggregate"] = aggregate;
  return py::make_tuple(columns, summary);
}

py::dict Compare(py::handle table, py::handle metrics_obj, py::handle top,
                 const std::string& aggregate, const std::vector<std::string>& only) {
  const TopSpec spec = TopOf(top);
  const Aggregate agg = ParseAggregate(aggregate);
  const ScoreTable t = TableOf(table);
  std::vector<std::string> metrics =
      metrics_obj.is_none() ? AvailableMetrics(t, agg) : ParseMetricList(MetricList(metrics_obj));
  if (metrics.empty()) ThrowInvalid("compare: the table has no metric columns to compare");
  std::vector<std::pair<std::string, std::vector<std::size_t>>> picks;  // --only A-B[-C...]
  for (const std::string& s : only) {
    try {
      picks.emplace_back(s, ParseOnlySpec(s, metrics));
    } catch (const InvalidInput& e) {
      ThrowInvalid("compare: only = {}", e.what());
    }
  }
  const std::vector<FailureSet> sets = BuildFailureSets(t, metrics, spec, agg);
  const CorrelationMatrix spearman = RankCorrelationMatrix(t, metrics, agg);
  const OverlapMatrix overlap = ComputeOverlapMatrix(sets);
  const auto n = static_cast<py::ssize_t>(metrics.size());
  py::array_t<double> overlap_a({n, n}), spearman_a({n, n});
  std::copy(overlap.values.begin(), overlap.values.end(), overlap_a.mutable_data());
  std::copy(spearman.values.begin(), spearman.values.end(), spearman_a.mutable_data());
  const auto ids = [&](const std::vector<std::size_t>& rows) {
    std::vector<std::string> out;
    for (const std::size_t r : rows) out.push_back(t.scenes[r]);
    return ObjectColumn(out);
  };
  py::dict set_ids, only_ids;
  for (const FailureSet& s : sets) set_ids[py::str(s.name)] = ids(s.scenes);
  for (const auto& [s, picked] : picks) {
    std::vector<FailureSet> others;
    for (std::size_t i = 1; i < picked.size(); ++i) others.push_back(sets[picked[i]]);
    only_ids[py::str(s)] = ids(OnlyIn(sets[picked[0]], others));
  }
  py::dict out;
  out["metrics"] = metrics;
  out["sets"] = set_ids;
  out["overlap"] = overlap_a;
  out["spearman"] = spearman_a;
  out["only"] = only_ids;
  return out;
}

StepTable StepTableOf(py::handle table) {
  const Columns c = ColumnsOf(table, {"replan", "step"});
  StepTable t;
  t.columns = c.names;
  t.scenes = c.scenes;
  const auto key = [&](const char* name) {
    const py::array a = py::array::ensure(table.attr("__getitem__")(name));
    if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u') || a.ndim() != 1 ||
        a.shape(0) != static_cast<py::ssize_t>(c.scenes.size()))
      ThrowInvalid("table: column {} must hold {} integers", name, c.scenes.size());
    return py::array_t<std::int64_t, py::array::forcecast>::ensure(a);
  };
  const auto replan = key("replan"), step = key("step");
  for (std::size_t i = 0; i < c.scenes.size(); ++i) {
    t.replan.push_back(static_cast<int>(replan.data()[i]));
    t.step.push_back(step.data()[i]);
  }
  t.values.resize(c.scenes.size() * c.names.size());
  for (std::size_t j = 0; j < c.names.size(); ++j)
    for (std::size_t i = 0; i < c.scenes.size(); ++i)
      t.values[i * c.names.size() + j] = c.values[j].data()[i];
  return t;
}

}  // namespace

void BindScoring(py::module_& m) {
  m.def("_score", &Score, py::arg("inputs"), py::arg("metrics"), py::arg("beta"), py::arg("min_k"),
        py::arg("trfd_p"), py::arg("precision"), py::arg("closed_loop"), py::arg("threads"),
        py::arg("steps"));
  m.def("_mine", &Mine, py::arg("table"), py::arg("metric"), py::arg("top"), py::arg("aggregate"));
  m.def("_compare", &Compare, py::arg("table"), py::arg("metrics"), py::arg("top"),
        py::arg("aggregate"), py::arg("only"));
  m.def("_read_scores", [](const std::filesystem::path& path) {
    const ScoreTable t = ReadScoreTable(path);
    return py::make_tuple(ScoreColumns(t), ParamsDict(t.params));
  });
  m.def("_read_steps", [](const std::filesystem::path& path) {
    ScoreParams params;
    const StepTable t = ReadStepTable(path, &params);
    return py::make_tuple(StepColumns(t), ParamsDict(params));
  });
  m.def("_write_scores", [](py::handle table, const std::filesystem::path& path) {
    WriteScoreTable(TableOf(table), path);
  });
  m.def("_write_steps", [](py::handle table, const std::filesystem::path& path) {
    WriteStepTable(StepTableOf(table), ParamsOf(table), path);
  });
  m.def("_scene_columns", [](py::handle metrics, bool closed_loop) {
    ScoreOptions options;
    options.metrics = MetricSet::Parse(MetricList(metrics));
    options.closed_loop = closed_loop;
    return SceneColumns(options);
  });
}

}  // namespace hindsight::python
