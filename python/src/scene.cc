// Scenes in Python (docs/python.md): read-only views of a Deployment
// (driving/log/deployment.h) whose arrays are zero-copy NumPy views, the store
// (driving/io/store.h), and scenes built from dicts of NumPy arrays.
//
// A dict becomes a scene through the JSON reader itself (driving/io/deployment_json.h):
// the dict is turned into the same JSON tree a file would hold and parsed, so
// a scene built in Python passes exactly the checks, and fails with exactly
// the one-line messages, of `hindsight import`.
#include <fmt/format.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/error.h"
#include "driving/io/deployment_json.h"
#include "driving/io/scene_sources.h"
#include "driving/io/store.h"
#include "python/src/common.h"
#include "storage/json_guard.h"

namespace hindsight::python {
namespace {

using Json = nlohmann::ordered_json;

static_assert(sizeof(State) == 4 * sizeof(double) && alignof(State) == alignof(double));
static_assert(sizeof(Point2) == 2 * sizeof(double) && alignof(Point2) == alignof(double));

// ---------------------------------------------------------------------------
// Python objects -> the JSON tree of hindsight.deployment/1.

class JsonBuilder {
 public:
  JsonBuilder(const std::string& source, std::string scene)
      : source_(source), scene_(std::move(scene)) {}

  /// The JSON value of `obj` (the whole document at depth 0).
  Json Convert(py::handle obj, int depth) {
    PyObject* o = obj.ptr();
    if (o == Py_None) return nullptr;
    if (PyBool_Check(o)) return o == Py_True;
    if (PyLong_Check(o)) return Integer(o);
    if (PyFloat_Check(o)) return Number(PyFloat_AsDouble(o));
    if (PyUnicode_Check(o)) return obj.cast<std::string>();
    if (py::isinstance<py::array>(obj)) return FromArray(obj.cast<py::array>(), depth);
    const bool mapping = PyDict_Check(o) || IsMapping(obj);
    if (mapping || PyList_Check(o) || PyTuple_Check(o)) {
      if (depth >= kMaxJsonDepth) TooDeep();
      if (!mapping) {
        Json out = Json::array();
        const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
        for (std::size_t i = 0; i < seq.size(); ++i) {
          path_.push_back(i);
          out.push_back(Convert(seq[i], depth + 1));
          path_.pop_back();
        }
        return out;
      }
      Json out = Json::object();
      for (const auto& [key, value] : py::dict(py::reinterpret_borrow<py::object>(obj))) {
        if (!PyUnicode_Check(key.ptr()))
          throw py::type_error(fmt::format("{}: {} key {}: keys must be strings", Where(),
                                           path_.empty() ? "top-level" : Path(),
                                           py::repr(key).cast<std::string>()));
        std::string k = key.cast<std::string>();
        path_.push_back(k);
        out[std::move(k)] = Convert(value, depth + 1);
        path_.pop_back();
      }
      return out;
    }
    // NumPy scalars (np.int64, np.bool_, ...) and anything else NumPy reads.
    if (py::isinstance(obj, py::module_::import("numpy").attr("generic")))
      return FromArray(py::array::ensure(obj), depth);
    throw py::type_error(fmt::format(
        "{}: {} = {}: a {} cannot be written in a log (numbers, strings, bools, None, lists, "
        "dicts and NumPy arrays can)",
        Where(), Path(), py::repr(obj).cast<std::string>().substr(0, 60),
        py::str(py::type::of(obj).attr("__name__")).cast<std::string>()));
  }

 private:
  // One step of the path to the value being converted: a key or an index.
  using PathPart = std::variant<std::string, std::size_t>;

  // The field path as the JSON reader writes it: "replans[3].candidates[0][2]".
  // Built only for a message, never per value.
  std::string Path() const {
    std::string out;
    for (const PathPart& part : path_) {
      if (const auto* key = std::get_if<std::string>(&part)) {
        out += out.empty() ? *key : "." + *key;
      } else {
        out += fmt::format("[{}]", std::get<std::size_t>(part));
      }
    }
    return out;
  }

  std::string Where() const {
    return scene_.empty() ? source_ : fmt::format("{}: scene \"{}\"", source_, scene_);
  }

  [[noreturn]] void TooDeep() const {
    ThrowInvalid("{}: JSON nested deeper than {} levels: no hindsight format nests that deep",
                 source_, kMaxJsonDepth);
  }

  static bool IsMapping(py::handle obj) {
    static PyObject* abc =
        py::object(py::module_::import("collections.abc").attr("Mapping")).release().ptr();
    return PyObject_IsInstance(obj.ptr(), abc) == 1;
  }

  // A Python int: an int64, or beyond 64 bits a float (as the JSON reader
  // reads such a literal, which it then refuses where an integer belongs).
  static Json Integer(PyObject* o) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(o, &overflow);
    if (overflow == 0) return static_cast<std::int64_t>(v);
    const double d = PyLong_AsDouble(o);
    if (d == -1.0 && PyErr_Occurred()) throw py::error_already_set();
    return d;
  }

  // Non-finite numbers are not JSON: the reader's rule, worded as
  // ValidateDeployment words it.
  Json Number(double v) const {
    if (!std::isfinite(v))
      throw InvalidInput(FieldErrorMessage(source_, scene_, Path(), fmt::format("{}", v),
                                           "must be a finite number"));
    return v;
  }

  // An array of any rank: nested JSON arrays. In a float array of rank >= 2,
  // a row (last axis) of NaN only is `null`, an unobserved row of `states`.
  Json FromArray(const py::array& raw, int depth) {
    const char kind = raw.dtype().kind();
    if (kind == 'U' || kind == 'S' || kind == 'O') return Convert(raw.attr("tolist")(), depth);
    if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f')
      throw py::type_error(fmt::format("{}: {}: arrays of dtype {} cannot be written in a log",
                                       Where(), Path(), py::str(raw.dtype()).cast<std::string>()));
    if (depth + raw.ndim() > kMaxJsonDepth) TooDeep();
    const std::vector<py::ssize_t> shape(raw.shape(), raw.shape() + raw.ndim());
    const auto never = [](std::size_t, std::size_t) { return false; };
    if (kind == 'f') {
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
      const double* v = a.data();
      return Walk(
          shape, [&](std::size_t i) { return Number(v[i]); },
          [&](std::size_t first, std::size_t n) {
            if (shape.size() < 2 || n == 0) return false;
            return std::all_of(v + first, v + first + n, [](double x) { return std::isnan(x); });
          });
    }
    if (kind == 'b') {
      const auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(raw);
      return Walk(
          shape, [&](std::size_t i) { return Json(a.data()[i]); }, never);
    }
    if (kind == 'u') {
      const auto a =
          py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(raw);
      return Walk(
          shape, [&](std::size_t i) { return Json(a.data()[i]); }, never);
    }
    const auto a =
        py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(raw);
    return Walk(
        shape, [&](std::size_t i) { return Json(a.data()[i]); }, never);
  }

  // Nested arrays over a C-order buffer: `element(i)` is flat element i (the
  // path names it), `null_row(first, n)` says whether the row of n elements at
  // `first` is written as null.
  template <typename Element, typename NullRow>
  Json Walk(const std::vector<py::ssize_t>& shape, const Element& element,
            const NullRow& null_row) {
    if (shape.empty()) return element(0);
    std::vector<std::size_t> stride(shape.size(), 1);
    for (std::size_t d = shape.size() - 1; d > 0; --d)
      stride[d - 1] = stride[d] * static_cast<std::size_t>(shape[d]);
    const auto walk = [&](const auto& self, std::size_t dim, std::size_t offset) -> Json {
      const bool last = dim + 1 == shape.size();
      if (last && null_row(offset, static_cast<std::size_t>(shape[dim]))) return nullptr;
      Json out = Json::array();
      for (py::ssize_t i = 0; i < shape[dim]; ++i) {
        const std::size_t at = offset + static_cast<std::size_t>(i) * stride[dim];
        path_.push_back(static_cast<std::size_t>(i));
        out.push_back(last ? element(at) : self(self, dim + 1, at));
        path_.pop_back();
      }
      return out;
    };
    return walk(walk, 0, 0);
  }

  const std::string& source_;
  std::string scene_;
  std::vector<PathPart> path_;  ///< to the value being converted
};

// The scene of a dict laid out as a hindsight.deployment/1 document (NumPy
// arrays where the format has lists), checked by the JSON reader.
Scene SceneFromDict(py::handle doc, const std::string& source) {
  if (!PyDict_Check(doc.ptr()) &&
      PyObject_IsInstance(doc.ptr(),
                          py::module_::import("collections.abc").attr("Mapping").ptr()) != 1)
    throw py::type_error(
        fmt::format("{}: expected a dict laid out as a hindsight.deployment/1 "
                    "document (docs/format.md), got a {}",
                    source, py::str(py::type::of(doc).attr("__name__")).cast<std::string>()));
  const py::dict d(py::reinterpret_borrow<py::object>(doc));
  std::string scene;
  if (d.contains("scene") && PyUnicode_Check(py::object(d["scene"]).ptr()))
    scene = d["scene"].cast<std::string>();
  const Json json = JsonBuilder(source, scene).Convert(doc, 0);
  py::gil_scoped_release release;
  std::string text;
  try {
    text = json.dump();
  } catch (const Json::type_error& e) {  // a string that is not UTF-8
    ThrowInvalid("{}: {}", source, JsonErrorText(e));
  }
  return {std::make_shared<const Deployment>(ParseDeploymentJson(text, source)), source};
}

// A Scene, or a dict made one.
Scene AsScene(py::handle obj, const std::string& source) {
  if (py::isinstance<Scene>(obj)) return obj.cast<Scene>();
  return SceneFromDict(obj, source);
}

// ---------------------------------------------------------------------------
// Scene -> a dict of NumPy arrays (copies), the layout SceneFromDict reads.

template <typename T>
py::array_t<double> CopyRows(const std::vector<T>& rows, std::vector<py::ssize_t> shape) {
  py::array_t<double> out(shape);
  if (!rows.empty()) std::memcpy(out.mutable_data(), rows.data(), rows.size() * sizeof(T));
  return out;
}

py::dict SceneToDict(const Deployment& d) {
  py::dict doc;
  doc["format"] = kDeploymentFormat;
  doc["scene"] = d.scene;
  doc["dt_s"] = d.dt_s;
  doc["seed"] = d.seed;
  py::list lanes;
  for (const Lane& lane : d.map.lanes) {
    py::dict l;
    l["id"] = lane.id;
    l["centerline"] =
        CopyRows(lane.centerline, {static_cast<py::ssize_t>(lane.centerline.size()), 2});
    l["width_m"] = lane.width_m;
    l["left"] = lane.left ? py::object(py::str(*lane.left)) : py::none();
    l["right"] = lane.right ? py::object(py::str(*lane.right)) : py::none();
    l["successors"] = py::cast(lane.successors);
    if (lane.speed_limit_mps) l["speed_limit_mps"] = *lane.speed_limit_mps;
    lanes.append(l);
  }
  py::dict map;
  map["lanes"] = lanes;
  doc["map"] = map;
  py::list agents;
  py::dict states;
  for (const Agent& a : d.agents) {
    py::dict aj;
    aj["id"] = a.id;
    aj["type"] = a.type;
    aj["length_m"] = a.size.length_m;
    aj["width_m"] = a.size.width_m;
    aj["ego"] = a.is_ego;
    agents.append(aj);
    auto rows = CopyRows(a.rows, {static_cast<py::ssize_t>(a.rows.size()), 4});
    double* p = rows.mutable_data();
    for (std::size_t r = 0; r < a.rows.size(); ++r)
      if (!a.observed[r]) std::fill(p + 4 * r, p + 4 * r + 4, std::nan(""));
    states[py::str(a.id)] = rows;
  }
  doc["agents"] = agents;
  doc["states"] = states;
  py::dict reward, params;
  reward["name"] = d.reward.name;
  for (const auto& [name, value] : d.reward.params) params[py::str(name)] = value;
  reward["params"] = params;
  doc["reward"] = reward;
  py::list replans;
  for (const Replan& r : d.replans) {
    py::dict rj;
    rj["step"] = r.step;
    rj["candidates"] = CopyRows(r.candidates, {r.num_candidates, r.horizon, 4});
    rj["executed"] = r.executed;
    if (!r.predictions.empty()) {
      py::dict predictions;
      for (const HumanPrediction& p : r.predictions) {
        py::dict pj;
        pj["probs"] = CopyRows(p.probs, {p.num_modes});
        pj["modes"] = CopyRows(p.modes, {p.num_modes, p.horizon, 2});
        predictions[py::str(d.agents[p.agent].id)] = pj;
      }
      rj["predictions"] = predictions;
    }
    if (r.predicted_rewards)
      rj["predicted_rewards"] =
          CopyRows(*r.predicted_rewards, {static_cast<py::ssize_t>(r.predicted_rewards->size())});
    replans.append(rj);
  }
  doc["replans"] = replans;
  if (!d.closed_loop.empty()) {
    py::dict m;
    for (const auto& [name, value] : d.closed_loop) m[py::str(name)] = value;
    doc["closed_loop"] = m;
  }
  if (!d.provenance.empty()) {
    py::dict m;
    for (const auto& [key, value] : d.provenance) m[py::str(key)] = value;
    doc["provenance"] = m;
  }
  return doc;
}

// ---------------------------------------------------------------------------
// Views of the parts of a scene: each holds the scene, its arrays are
// read-only NumPy views into it.

using SharedScene = std::shared_ptr<const Deployment>;

py::array F64View(const SharedScene& d, const void* data, std::vector<py::ssize_t> shape) {
  return ReadOnlyView(py::dtype::of<double>(), shape, data, d);
}

struct LaneView {
  SharedScene d;
  int index;
  const Lane& get() const { return d->map.lanes[index]; }
};

struct MapView {
  SharedScene d;
};

struct AgentView {
  SharedScene d;
  int index;
  const Agent& get() const { return d->agents[index]; }
};

struct PredictionView {
  SharedScene d;
  int replan, index;
  const HumanPrediction& get() const { return d->replans[replan].predictions[index]; }
};

struct ReplanView {
  SharedScene d;
  int index;
  const Replan& get() const { return d->replans[index]; }
};

struct RewardView {
  SharedScene d;
};

template <typename T>
py::dict PairsDict(const std::vector<std::pair<std::string, T>>& pairs) {
  py::dict out;
  for (const auto& [k, v] : pairs) out[py::str(k)] = v;
  return out;
}

py::tuple StateColumns() { return py::make_tuple("x_m", "y_m", "heading_rad", "speed_mps"); }
py::tuple PointColumns() { return py::make_tuple("x_m", "y_m"); }

// The observed mask as bool: a zero-copy view when every byte is 0 or 1 (as
// the readers write it), else a copy.
py::array ObservedView(const SharedScene& d, const Agent& a) {
  const bool clean =
      std::all_of(a.observed.begin(), a.observed.end(), [](std::uint8_t v) { return v <= 1; });
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(a.observed.size())};
  if (clean) return ReadOnlyView(py::dtype::of<bool>(), shape, a.observed.data(), d);
  py::array_t<bool> copy(shape);
  for (std::size_t i = 0; i < a.observed.size(); ++i) copy.mutable_data()[i] = a.observed[i] != 0;
  return copy;
}

void BindSceneViews(py::module_& m) {
  py::class_<LaneView>(m, "Lane", "One lane of a scene's map (docs/format.md map.lanes[i]).")
      .def_property_readonly("index", [](const LaneView& v) { return v.index; })
      .def_property_readonly("id", [](const LaneView& v) { return v.get().id; })
      .def_property_readonly(
          "centerline",
          [](const LaneView& v) {
            const auto& c = v.get().centerline;
            return F64View(v.d, c.data(), {static_cast<py::ssize_t>(c.size()), 2});
          },
          "[P, 2] float64 view: centreline points x_m, y_m in the world frame (m).")
      .def_property_readonly("width_m", [](const LaneView& v) { return v.get().width_m; })
      .def_property_readonly("left", [](const LaneView& v) { return v.get().left; })
      .def_property_readonly("right", [](const LaneView& v) { return v.get().right; })
      .def_property_readonly("successors", [](const LaneView& v) { return v.get().successors; })
      .def_property_readonly("speed_limit_mps",
                             [](const LaneView& v) { return v.get().speed_limit_mps; })
      .def("__repr__", [](const LaneView& v) {
        return fmt::format("<hindsight.Lane \"{}\": {} points, width {} m>", v.get().id,
                           v.get().centerline.size(), v.get().width_m);
      });

  py::class_<MapView>(m, "Map", "A scene's road map: its lanes in file order.")
      .def_property_readonly("lanes",
                             [](const MapView& v) {
                               py::list out;
                               for (int i = 0; i < static_cast<int>(v.d->map.lanes.size()); ++i)
                                 out.append(LaneView{v.d, i});
                               return out;
                             })
      .def(
          "lane",
          [](const MapView& v, const std::string& id) {
            const int i = v.d->map.FindLane(id);
            if (i < 0) throw py::key_error(fmt::format("no lane \"{}\" in the map", id));
            return LaneView{v.d, i};
          },
          py::arg("id"), "The lane with this id (KeyError when none).")
      .def("__len__", [](const MapView& v) { return v.d->map.lanes.size(); })
      .def("__repr__", [](const MapView& v) {
        return fmt::format("<hindsight.Map: {} lanes>", v.d->map.lanes.size());
      });

  py::class_<AgentView>(m, "Agent", "One agent of a scene and its observed states.")
      .def_property_readonly("index", [](const AgentView& v) { return v.index; })
      .def_property_readonly("id", [](const AgentView& v) { return v.get().id; })
      .def_property_readonly("type", [](const AgentView& v) { return v.get().type; })
      .def_property_readonly("length_m", [](const AgentView& v) { return v.get().size.length_m; })
      .def_property_readonly("width_m", [](const AgentView& v) { return v.get().size.width_m; })
      .def_property_readonly("is_ego", [](const AgentView& v) { return v.get().is_ego; })
      .def_property_readonly(
          "rows",
          [](const AgentView& v) {
            const auto& r = v.get().rows;
            return F64View(v.d, r.data(), {static_cast<py::ssize_t>(r.size()), 4});
          },
          "[R, 4] float64 view: row r is the state at step r, columns STATE_COLUMNS\n"
          "(x_m, y_m, heading_rad, speed_mps); rows where `observed` is False hold zeros.")
      .def_property_readonly(
          "observed", [](const AgentView& v) { return ObservedView(v.d, v.get()); },
          "[R] bool view: True where the agent was observed (its row was not null).")
      .def_property_readonly("num_rows", [](const AgentView& v) { return v.get().rows.size(); })
      .def_property_readonly_static("columns", [](py::object) { return StateColumns(); })
      .def("__repr__", [](const AgentView& v) {
        const Agent& a = v.get();
        return fmt::format("<hindsight.Agent \"{}\" ({}{}): {} rows>", a.id, a.type,
                           a.is_ego ? ", ego" : "", a.rows.size());
      });

  py::class_<PredictionView>(m, "Prediction",
                             "What the planner predicted for one human at a replan.")
      .def_property_readonly(
          "agent", [](const PredictionView& v) { return v.get().agent; },
          "Index of the human in scene.agents.")
      .def_property_readonly("agent_id",
                             [](const PredictionView& v) { return v.d->agents[v.get().agent].id; })
      .def_property_readonly("num_modes", [](const PredictionView& v) { return v.get().num_modes; })
      .def_property_readonly("horizon", [](const PredictionView& v) { return v.get().horizon; })
      .def_property_readonly(
          "probs",
          [](const PredictionView& v) {
            return F64View(v.d, v.get().probs.data(), {v.get().num_modes});
          },
          "[M] float64 view: the modes' probabilities.")
      .def_property_readonly(
          "modes",
          [](const PredictionView& v) {
            const HumanPrediction& p = v.get();
            return F64View(v.d, p.modes.data(), {p.num_modes, p.horizon, 2});
          },
          "[M, H, 2] float64 view: mode m's predicted position x_m, y_m (m) at step + h + 1.")
      .def("__repr__", [](const PredictionView& v) {
        return fmt::format("<hindsight.Prediction of \"{}\": {} modes x {} steps>",
                           v.d->agents[v.get().agent].id, v.get().num_modes, v.get().horizon);
      });

  py::class_<ReplanView>(m, "Replan", "One replanning step: candidates, executed, predictions.")
      .def_property_readonly("index", [](const ReplanView& v) { return v.index; })
      .def_property_readonly(
          "step", [](const ReplanView& v) { return v.get().step; },
          "The simulation step of the replan (a row index of the states).")
      .def_property_readonly("num_candidates",
                             [](const ReplanView& v) { return v.get().num_candidates; })
      .def_property_readonly("horizon", [](const ReplanView& v) { return v.get().horizon; })
      .def_property_readonly(
          "candidates",
          [](const ReplanView& v) {
            const Replan& r = v.get();
            return F64View(v.d, r.candidates.data(), {r.num_candidates, r.horizon, 4});
          },
          "[K, H, 4] float64 view: candidate k's planned ego state at step + h + 1, columns\n"
          "STATE_COLUMNS.")
      .def_property_readonly("executed", [](const ReplanView& v) { return v.get().executed; })
      .def_property_readonly("predictions",
                             [](const ReplanView& v) {
                               py::list out;
                               const int n = static_cast<int>(v.get().predictions.size());
                               for (int i = 0; i < n; ++i)
                                 out.append(PredictionView{v.d, v.index, i});
                               return out;
                             })
      .def_property_readonly(
          "predicted_rewards",
          [](const ReplanView& v) -> py::object {
            const auto& p = v.get().predicted_rewards;
            if (!p) return py::none();
            return F64View(v.d, p->data(), {static_cast<py::ssize_t>(p->size())});
          },
          "[n] float64 view: the executed candidate's reward under each predicted joint mode\n"
          "(TRFD), or None when the log has none.")
      .def("__repr__", [](const ReplanView& v) {
        const Replan& r = v.get();
        return fmt::format(
            "<hindsight.Replan {} at step {}: {} candidates x {} steps, executed {}>", v.index,
            r.step, r.num_candidates, r.horizon, r.executed);
      });

  py::class_<RewardView>(m, "Reward", "The reward a scene is scored with.")
      .def_property_readonly("name", [](const RewardView& v) { return v.d->reward.name; })
      .def_property_readonly(
          "params", [](const RewardView& v) { return PairsDict(v.d->reward.params); },
          "Parameter name -> value, in file order (a new dict).")
      .def("__repr__", [](const RewardView& v) {
        return fmt::format("<hindsight.Reward \"{}\": {} params>", v.d->reward.name,
                           v.d->reward.params.size());
      });
}

void BindScene(py::module_& m) {
  py::class_<Scene>(m, "Scene",
                    "One scene of a deployment log (hindsight.deployment/1, docs/format.md), "
                    "read-only.\nIts arrays are zero-copy, read-only NumPy views that keep the "
                    "scene alive.\nBuild one with Scene.from_dict(); to_dict() gives an editable "
                    "copy.")
      .def_static("from_dict", &SceneFromDict, py::arg("doc"), py::arg("source") = "<dict>",
                  "A scene from a dict laid out as a hindsight.deployment/1 document\n"
                  "(docs/format.md), with NumPy arrays allowed wherever the format has lists\n"
                  "(a row of NaN in a float array of rank >= 2 is an unobserved row, null).\n"
                  "Checked by the same reader as `hindsight import`: InvalidInput with the\n"
                  "same one-line message, `source` in place of the file name.")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            py::gil_scoped_release release;
            return Scene{std::make_shared<const Deployment>(ParseDeploymentJson(text, source)),
                         source};
          },
          py::arg("text"), py::arg("source") = "<json>",
          "A scene from the text of one hindsight.deployment/1 document.")
      .def_property_readonly(
          "scene", [](const Scene& s) { return s.d->scene; }, "The scene id.")
      .def_property_readonly(
          "id", [](const Scene& s) { return s.d->scene; }, "The scene id (the same as .scene).")
      .def_property_readonly("dt_s", [](const Scene& s) { return s.d->dt_s; })
      .def_property_readonly("seed", [](const Scene& s) { return s.d->seed; })
      .def_property_readonly(
          "origin", [](const Scene& s) { return s.origin; },
          "Where the scene was read from: a store, a file, or the source of "
          "from_dict.")
      .def_property_readonly("map", [](const Scene& s) { return MapView{s.d}; })
      .def_property_readonly("agents",
                             [](const Scene& s) {
                               py::list out;
                               for (int i = 0; i < static_cast<int>(s.d->agents.size()); ++i)
                                 out.append(AgentView{s.d, i});
                               return out;
                             })
      .def_property_readonly("ego",
                             [](const Scene& s) {
                               return AgentView{s.d, s.d->ego_index()};
                             })
      .def(
          "agent",
          [](const Scene& s, const std::string& id) {
            const int i = s.d->FindAgent(id);
            if (i < 0)
              throw py::key_error(fmt::format("scene \"{}\" has no agent \"{}\"", s.d->scene, id));
            return AgentView{s.d, i};
          },
          py::arg("id"), "The agent with this id (KeyError when none).")
      .def_property_readonly("reward", [](const Scene& s) { return RewardView{s.d}; })
      .def_property_readonly("replans",
                             [](const Scene& s) {
                               py::list out;
                               for (int i = 0; i < static_cast<int>(s.d->replans.size()); ++i)
                                 out.append(ReplanView{s.d, i});
                               return out;
                             })
      .def_property_readonly(
          "closed_loop", [](const Scene& s) { return PairsDict(s.d->closed_loop); },
          "Closed-loop measure -> value (a new dict; empty when none).")
      .def_property_readonly(
          "provenance", [](const Scene& s) { return PairsDict(s.d->provenance); },
          "Key -> text: where the log came from (a new dict).")
      .def(
          "to_dict", [](const Scene& s) { return SceneToDict(*s.d); },
          "An editable copy: the hindsight.deployment/1 document as a dict of NumPy arrays\n"
          "(states [R, 4] with unobserved rows NaN; candidates [K, H, 4]; probs [M]; modes\n"
          "[M, H, 2]). Scene.from_dict(scene.to_dict()) == scene.")
      .def(
          "to_json",
          [](const Scene& s, std::optional<int> indent) {
            return WriteDeploymentJson(*s.d, indent.value_or(-1));
          },
          py::arg("indent") = py::none(),
          "The scene's hindsight.deployment/1 document: compact (byte-identical to `hindsight\n"
          "export`) or pretty-printed with `indent` spaces.")
      .def(py::pickle(
          [](const Scene& s) { return py::make_tuple(WriteDeploymentJson(*s.d), s.origin); },
          [](const py::tuple& t) {
            const auto text = t[0].cast<std::string>();
            const auto origin = t[1].cast<std::string>();
            return Scene{std::make_shared<const Deployment>(ParseDeploymentJson(text, origin)),
                         origin};
          }))
      .def("__eq__", [](const Scene& a, const Scene& b) { return *a.d == *b.d; })
      .def("__ne__", [](const Scene& a, const Scene& b) { return !(*a.d == *b.d); })
      .def("__repr__", [](const Scene& s) {
        return fmt::format("<hindsight.Scene \"{}\": {} agents, {} replans, dt {} s>", s.d->scene,
                           s.d->agents.size(), s.d->replans.size(), s.d->dt_s);
      });
  m.attr("Scene").attr("__hash__") = py::none();
  m.attr("STATE_COLUMNS") = StateColumns();
  m.attr("POINT_COLUMNS") = PointColumns();
}

// ---------------------------------------------------------------------------
// The store.

class Store {
 public:
  Store(const std::filesystem::path& path, const std::string& mode) : path_(path.string()) {
    DeploymentStore::Mode m;
    if (mode == "r") {
      m = DeploymentStore::Mode::kReadOnly;
    } else if (mode == "r+") {
      m = DeploymentStore::Mode::kReadWrite;
    } else if (mode == "a") {
      m = DeploymentStore::Mode::kCreate;
    } else {
      throw py::value_error(fmt::format(
          "Store(\"{}\"): mode = \"{}\": must be \"r\" (read-only), \"r+\" (read-write) or \"a\" "
          "(create when missing)",
          path_, mode));
    }
    mode_ = mode;
    store_.emplace(DeploymentStore::Open(path, m));
  }

  DeploymentStore& get() {
    if (!store_) throw py::value_error(fmt::format("{}: the store is closed", path_));
    return *store_;
  }
  const std::string& path() const { return path_; }
  const std::string& mode() const { return mode_; }
  bool closed() const { return !store_.has_value(); }
  void Close() { store_.reset(); }

  Scene At(py::ssize_t i) {
    const auto n = static_cast<py::ssize_t>(get().Count());
    if (i < 0) i += n;
    if (i < 0 || i >= n)
      throw py::index_error(fmt::format("{}: scene index out of range ({} scenes)", path_, n));
    return {std::make_shared<const Deployment>(get().GetAt(static_cast<std::size_t>(i))), path_};
  }
  Scene ById(const std::string& id) {
    if (!get().Has(id))
      throw py::key_error(fmt::format("{}: no scene \"{}\" in the store", path_, id));
    return {std::make_shared<const Deployment>(get().Get(id)), path_};
  }

 private:
  std::string path_, mode_;
  std::optional<DeploymentStore> store_;
};

struct StoreIterator {
  Store* store;
  std::size_t next = 0;
};

bool IsStorePath(const std::string& path) {
  return path.ends_with(".db") || path.ends_with(".sqlite");
}

// The scenes of `scenes`: one Scene or dict, or a sequence of them; dicts are
// named "<dict>[i]" in messages.
std::vector<Scene> ScenesOf(py::handle scenes) {
  std::vector<Scene> out;
  if (py::isinstance<Scene>(scenes) || PyDict_Check(scenes.ptr())) {
    out.push_back(AsScene(scenes, "<dict>"));
    return out;
  }
  if (PyUnicode_Check(scenes.ptr()) || !py::isinstance<py::iterable>(scenes))
    throw py::type_error("scenes: expected a Scene, a dict or a sequence of them");
  std::size_t i = 0;
  for (py::handle s : scenes) out.push_back(AsScene(s, fmt::format("<dict>[{}]", i++)));
  return out;
}

// Scene ids are keys: each once in what is written.
void CheckUniqueIds(const std::vector<Scene>& scenes, const std::string& where) {
  std::map<std::string, std::size_t> seen;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto [it, inserted] = seen.emplace(scenes[i].d->scene, i);
    if (!inserted)
      ThrowInvalid(
          "{}: scene \"{}\" is given twice (scenes[{}] and scenes[{}]): scene ids must "
          "be unique",
          where, scenes[i].d->scene, it->second, i);
  }
}

void Put(DeploymentStore& store, const std::vector<Scene>& scenes, bool replace) {
  CheckUniqueIds(scenes, store.path());
  if (!replace)  // refuse before anything is written
    for (const Scene& s : scenes)
      if (store.Has(s.d->scene))
        ThrowInvalid("{}: scene \"{}\" is already stored (pass replace=True to replace it)",
                     store.path(), s.d->scene);
  // The GIL stays held: a DeploymentStore serves one thread at a time, and
  // Python threads may share a Store.
  for (const Scene& s : scenes) store.Put(*s.d, replace);
}

void BindStore(py::module_& m) {
  py::class_<StoreIterator>(m, "_StoreIterator")
      .def("__iter__", [](StoreIterator& it) -> StoreIterator& { return it; })
      .def("__next__", [](StoreIterator& it) {
        if (it.next >= it.store->get().Count()) throw py::stop_iteration();
        return it.store->At(static_cast<py::ssize_t>(it.next++));
      });

  py::class_<Store>(m, "Store",
                    "A deployment store (hindsight.store/1, a SQLite file): len(), ids(), "
                    "store[i] or store[\"scene-id\"],\niteration in insertion order, `in`, "
                    "put(); a context manager that closes it.")
      .def(py::init<const std::filesystem::path&, const std::string&>(), py::arg("path"),
           py::arg("mode") = "r",
           "Opens the store at `path`: mode \"r\" read-only (never writes; the file must be a\n"
           "store), \"r+\" read-write, \"a\" creates it when missing. IoError when it cannot be\n"
           "opened, InvalidInput when it is not a store.")
      .def_property_readonly("path", &Store::path)
      .def_property_readonly("mode", &Store::mode)
      .def_property_readonly("closed", &Store::closed)
      .def("__len__", [](Store& s) { return s.get().Count(); })
      .def(
          "ids", [](Store& s) { return s.get().Ids(); }, "Scene ids in insertion order.")
      .def("__contains__", [](Store& s, const std::string& id) { return s.get().Has(id); })
      .def("__getitem__", &Store::At, py::arg("index"))
      .def("__getitem__", &Store::ById, py::arg("id"))
      .def("__getitem__",
           [](Store& s, const py::slice& slice) {
             py::size_t start = 0, stop = 0, step = 0, length = 0;
             if (!slice.compute(s.get().Count(), &start, &stop, &step, &length))
               throw py::error_already_set();
             py::list out;
             for (py::size_t i = 0; i < length; ++i)
               out.append(s.At(static_cast<py::ssize_t>(start + i * step)));
             return out;
           })
      .def(
          "__iter__", [](Store& s) { return StoreIterator{&s}; }, py::keep_alive<0, 1>())
      .def(
          "put",
          [](Store& s, py::handle scenes, bool replace) {
            Put(s.get(), ScenesOf(scenes), replace);
          },
          py::arg("scenes"), py::arg("replace") = false,
          "Stores a Scene or dict, or a sequence of them, each in one transaction. An id\n"
          "already stored is an InvalidInput (nothing written) unless replace=True.")
      .def(
          "check",
          [](Store& s) {
            const StoreCheck c = s.get().Check();
            py::dict out;
            out["scenes"] = c.scenes;
            out["verified"] = c.verified;
            out["without_digest"] = c.without_digest;
            out["problems"] = c.problems;
            return out;
          },
          "`hindsight check`: SQLite's integrity check and every scene read back against its\n"
          "digest: {scenes, verified, without_digest, problems (one line each)}.")
      .def("close", &Store::Close)
      .def("__enter__", [](Store& s) -> Store& { return s; })
      .def("__exit__", [](Store& s, py::args) { s.Close(); })
      .def("__repr__", [](Store& s) {
        if (s.closed()) return fmt::format("<hindsight.Store \"{}\" (closed)>", s.path());
        return fmt::format("<hindsight.Store \"{}\": {} scenes, mode \"{}\">", s.path(),
                           s.get().Count(), s.mode());
      });
}

}  // namespace

void BindScenes(py::module_& m) {
  BindSceneViews(m);
  BindScene(m);
  BindStore(m);
  m.def(
      "read",
      [](py::handle paths) {
        // One path (str, os.PathLike) or a sequence of them.
        const py::object fspath = py::module_::import("os").attr("fspath");
        std::vector<std::string> inputs;
        if (PyUnicode_Check(paths.ptr()) || py::hasattr(paths, "__fspath__")) {
          inputs.push_back(fspath(paths).cast<std::string>());
        } else {
          for (py::handle p : paths) inputs.push_back(fspath(p).cast<std::string>());
        }
        std::vector<Scene> out;
        {
          py::gil_scoped_release release;
          auto source = OpenSceneSource(inputs);
          source->SetWorkers(1);
          for (std::size_t i = 0; i < source->size(); ++i)
            out.push_back(
                {std::make_shared<const Deployment>(source->Load(i, 0)), source->Origin(i)});
        }
        return out;
      },
      py::arg("paths"),
      "Every scene of a path or a list of paths of stores (.db) and JSON / JSON Lines files,\n"
      "in order, as a list (for a large store, iterate a Store instead). Scene ids must be\n"
      "unique across the inputs.");
  m.def(
      "write",
      [](const std::filesystem::path& path, py::handle scenes, bool replace) {
        const std::string p = path.string();
        const std::vector<Scene> all = ScenesOf(scenes);
        if (IsStorePath(p)) {
          auto store = DeploymentStore::Open(path, DeploymentStore::Mode::kCreate);
          Put(store, all, replace);
          return;
        }
        if (!p.ends_with(".json") && !p.ends_with(".jsonl"))
          ThrowInvalid(
              "{}: must end in .db or .sqlite (a store), .json (one scene) or .jsonl "
              "(JSON Lines)",
              p);
        CheckUniqueIds(all, p);
        std::vector<Deployment> copies;
        for (const Scene& s : all) copies.push_back(*s.d);
        py::gil_scoped_release release;
        WriteDeploymentFile(path, copies);
      },
      py::arg("path"), py::arg("scenes"), py::arg("replace") = false,
      "Writes a Scene or dict, or a sequence of them: to a store (.db / .sqlite, created\n"
      "when missing; an id already there is an InvalidInput unless replace=True), to one\n"
      ".json document (exactly one scene) or to JSON Lines (.jsonl, replaced whole), as\n"
      "`hindsight export` writes them.");
}

}  // namespace hindsight::python
