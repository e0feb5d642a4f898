// The Python module `hindsight._hindsight` (docs/python.md): its entry point,
// the translation of the library's exceptions, and the bare metric functions
// over NumPy arrays (docs/method.md §4.3) for planners that never write our
// log format.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "metrics/displacement.h"
#include "metrics/overlap.h"
#include "metrics/regret.h"
#include "metrics/trfd.h"
#include "python/src/common.h"

namespace hindsight::python {

py::array ReadOnlyView(const py::dtype& dtype, const std::vector<py::ssize_t>& shape,
                       const void* data, std::shared_ptr<const void> owner) {
  static const double kEmpty[1] = {0.0};  // an empty vector's data() may be null
  py::capsule base(new std::shared_ptr<const void>(std::move(owner)),
                   [](void* p) { delete static_cast<std::shared_ptr<const void>*>(p); });
  py::array a(dtype, shape, {}, data != nullptr ? data : kEmpty, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

std::string ShapeText(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i)
    out += fmt::format("{}{}", i > 0 ? ", " : "", a.shape(i));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

py::array_t<double, py::array::c_style> AsFloat64(py::handle obj, const std::string& what,
                                                  std::vector<int> ndims,
                                                  std::vector<std::pair<int, py::ssize_t>> fixed,
                                                  const std::string& expected) {
  py::array raw = py::array::ensure(obj);
  if (!raw)
    throw py::type_error(
        fmt::format("{}: expected {}, got a {}", what, expected,
                    py::str(py::type::of(obj).attr("__name__")).cast<std::string>()));
  const char kind = raw.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f')
    throw py::type_error(fmt::format("{}: expected {} of numbers, got dtype {}", what, expected,
                                     py::str(raw.dtype()).cast<std::string>()));
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  bool ok = std::find(ndims.begin(), ndims.end(), static_cast<int>(a.ndim())) != ndims.end();
  for (const auto& [axis, size] : fixed) {
    const int i = axis < 0 ? static_cast<int>(a.ndim()) + axis : axis;
    ok = ok && i >= 0 && i < a.ndim() && a.shape(i) == size;
  }
  if (!ok) ThrowInvalid("{}: expected {}, got shape {}", what, expected, ShapeText(a));
  return a;
}

namespace {

std::span<const double> Row(const py::array_t<double, py::array::c_style>& a, py::ssize_t row) {
  const auto k = static_cast<std::size_t>(a.shape(a.ndim() - 1));
  return {a.data() + static_cast<std::size_t>(row) * k, k};
}

// Rewards [K] or [N, K] (N replans of K candidates each).
py::array_t<double, py::array::c_style> Rewards(py::handle rewards) {
  return AsFloat64(rewards, "rewards", {1, 2}, {}, "[K] or [N, K] rewards (reward units)");
}

// One executed index (checked to fit an int; ComputeRegret checks the range).
int ExecutedIndex(py::handle executed, const std::string& what) {
  if (PyBool_Check(executed.ptr()) || !PyIndex_Check(executed.ptr()))
    throw py::type_error(fmt::format("{}: expected an integer index, got {}", what,
                                     py::repr(executed).cast<std::string>()));
  const auto v = py::reinterpret_steal<py::object>(PyNumber_Index(executed.ptr()));
  if (!v) throw py::error_already_set();
  int overflow = 0;
  const long long i = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
  if (overflow != 0 || i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max())
    ThrowInvalid("{}: expected an index of the candidates, got {}", what,
                 py::repr(v).cast<std::string>());
  return static_cast<int>(i);
}

// The executed indices of N replans: an integer array [N].
std::vector<int> ExecutedIndices(py::handle executed, py::ssize_t n) {
  py::array a = py::array::ensure(executed);
  if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    throw py::type_error("executed: expected an integer array [N] with rewards [N, K]");
  if (a.ndim() != 1 || a.shape(0) != n)
    ThrowInvalid("executed: expected [N] = [{}] indices with rewards [N, K], got shape {}", n,
                 ShapeText(a));
  std::vector<int> out;
  for (py::ssize_t i = 0; i < n; ++i)
    out.push_back(ExecutedIndex(a[py::int_(i)], fmt::format("executed[{}]", i)));
  return out;
}

// ComputeRegret over one row or every row; a row's error names the row.
template <typename F>
py::object EachReplan(py::handle rewards_obj, py::handle executed, double beta, F&& field) {
  const auto rewards = Rewards(rewards_obj);
  if (rewards.ndim() == 1)
    return field(ComputeRegret(Row(rewards, 0), ExecutedIndex(executed, "executed"), beta));
  const std::vector<int> exec = ExecutedIndices(executed, rewards.shape(0));
  py::list out;
  for (py::ssize_t i = 0; i < rewards.shape(0); ++i) {
    try {
      out.append(field(ComputeRegret(Row(rewards, i), exec[i], beta)));
    } catch (const InvalidInput& e) {
      ThrowInvalid("rewards[{}]: {}", i, e.what());
    }
  }
  return py::array::ensure(out);
}

py::dict RegretDict(const RegretResult& r) {
  py::dict d;
  d["rm"] = r.rm;
  d["grm"] = r.grm;
  d["executed"] = r.executed;
  d["best"] = r.best;
  d["r_exec"] = r.r_exec;
  d["r_best"] = r.r_best;
  d["p_exec"] = r.p_exec;
  d["p_best"] = r.p_best;
  return d;
}

// The arguments of ComputeDisplacement from arrays: modes [M, H, 2], probs
// [M], observed [H, 2], mask [H] (None: the rows of `observed` without NaN).
struct DisplacementInput {
  std::vector<Point2> modes, observed;
  std::vector<double> probs;
  std::vector<std::uint8_t> mask;
};

std::vector<Point2> Points(const py::array_t<double, py::array::c_style>& a) {
  std::vector<Point2> out(static_cast<std::size_t>(a.size() / 2));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {a.data()[2 * i], a.data()[2 * i + 1]};
  return out;
}

DisplacementInput Displacement(py::handle modes_obj, py::handle probs_obj, py::handle observed_obj,
                               py::handle mask_obj) {
  const auto modes = AsFloat64(modes_obj, "modes", {3}, {{-1, 2}}, "[M, H, 2] positions (m)");
  const py::ssize_t m = modes.shape(0), h = modes.shape(1);
  const auto probs =
      AsFloat64(probs_obj, "probs", {1}, {{0, m}}, fmt::format("[M] = [{}] probabilities", m));
  const auto observed = AsFloat64(observed_obj, "observed", {2}, {{0, h}, {1, 2}},
                                  fmt::format("[H, 2] = [{}, 2] observed positions (m)", h));
  DisplacementInput in{
      Points(modes), Points(observed), std::vector<double>(probs.data(), probs.data() + m), {}};
  if (mask_obj.is_none()) {
    for (const Point2& p : in.observed)
      in.mask.push_back(std::isnan(p.x_m) || std::isnan(p.y_m) ? 0 : 1);
  } else {
    const auto mask =
        AsFloat64(mask_obj, "mask", {1}, {{0, h}}, fmt::format("[H] = [{}] observed flags", h));
    for (py::ssize_t i = 0; i < h; ++i) in.mask.push_back(mask.data()[i] != 0 ? 1 : 0);
  }
  return in;
}

std::optional<HumanDisplacement> ComputeFrom(const DisplacementInput& in, int k) {
  return ComputeDisplacement(in.modes, in.probs, in.observed, in.mask, k);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void BindDisplacement(py::module_& m) {
  m.def(
      "displacement",
      [](py::handle modes, py::handle probs, py::handle observed, py::handle mask,
         int k) -> py::object {
        const auto d = ComputeFrom(Displacement(modes, probs, observed, mask), k);
        if (!d) return py::none();
        py::dict out;
        out["ade"] = d->errors.ade_m;
        out["fde"] = d->errors.fde_m;
        out["min_ade"] = d->errors.min_ade_m;
        out["min_fde"] = d->errors.min_fde_m;
        out["most_likely_mode"] = d->most_likely_mode;
        out["observed_rows"] = d->observed_rows;
        out["last_observed_row"] = d->last_observed_row;
        return out;
      },
      py::arg("modes"), py::arg("probs"), py::arg("observed"), py::arg("mask") = py::none(),
      py::arg("k") = 5,
      "Displacement errors of one human's predicted modes against its observed future\n"
      "(docs/method.md §4.3), over the observed rows. modes [M, H, 2] (m), probs [M] (only\n"
      "their order matters), observed [H, 2] (m), mask [H] (truthy where observed; None: the\n"
      "rows of `observed` without NaN), k >= 1 for minADE_k / minFDE_k. Returns a dict\n"
      "{ade, fde, min_ade, min_fde (m), most_likely_mode, observed_rows, last_observed_row},\n"
      "or None when no row is observed.");
  using Field = double DisplacementErrors::*;
  const auto one = [&m](const char* name, Field field, bool with_k, const char* doc) {
    if (with_k) {
      m.def(
          name,
          [field](py::handle modes, py::handle probs, py::handle observed, py::handle mask, int k) {
            const auto d = ComputeFrom(Displacement(modes, probs, observed, mask), k);
            return d ? d->errors.*field : kNaN;
          },
          py::arg("modes"), py::arg("probs"), py::arg("observed"), py::arg("mask") = py::none(),
          py::arg("k") = 5, doc);
    } else {
      m.def(
          name,
          [field](py::handle modes, py::handle probs, py::handle observed, py::handle mask) {
            const auto d = ComputeFrom(Displacement(modes, probs, observed, mask), 1);
            return d ? d->errors.*field : kNaN;
          },
          py::arg("modes"), py::arg("probs"), py::arg("observed"), py::arg("mask") = py::none(),
          doc);
    }
  };
  one("ade", &DisplacementErrors::ade_m, false,
      "ADE (m) of the most likely mode: the mean distance to the observed positions over the\n"
      "observed rows. Arguments as displacement(); NaN when no row is observed.");
  one("fde", &DisplacementErrors::fde_m, false,
      "FDE (m) of the most likely mode, at the last observed row. Arguments as\n"
      "displacement(); NaN when no row is observed.");
  one("min_ade", &DisplacementErrors::min_ade_m, true,
      "minADE_k (m): the smallest ADE of the k most probable modes. Arguments as\n"
      "displacement(); NaN when no row is observed.");
  one("min_fde", &DisplacementErrors::min_fde_m, true,
      "minFDE_k (m): the smallest FDE of the k most probable modes. Arguments as\n"
      "displacement(); NaN when no row is observed.");
}

}  // namespace

void BindErrors(py::module_& m) {
  // The classes live in hindsight/errors.py, which parses the field of a
  // field error out of the message; the translator only picks the class.
  const py::module_ errors = py::module_::import("hindsight.errors");
  static PyObject* invalid = py::object(errors.attr("InvalidInput")).release().ptr();
  static PyObject* io = py::object(errors.attr("IoError")).release().ptr();
  static PyObject* unavailable = py::object(errors.attr("Unavailable")).release().ptr();
  static PyObject* error = py::object(errors.attr("Error")).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& e) {
      PyErr_SetString(invalid, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(io, e.what());
    } catch (const Unavailable& e) {
      PyErr_SetString(unavailable, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error, e.what());
    }
  });
  (void)m;
}

void BindMetrics(py::module_& m) {
  m.def(
      "choice_probabilities",
      [](py::handle rewards_obj, double beta) {
        const auto rewards = Rewards(rewards_obj);
        py::array_t<double> out(
            std::vector<py::ssize_t>(rewards.shape(), rewards.shape() + rewards.ndim()));
        const py::ssize_t rows = rewards.ndim() == 1 ? 1 : rewards.shape(0);
        const auto k = static_cast<std::size_t>(rewards.shape(rewards.ndim() - 1));
        for (py::ssize_t i = 0; i < rows; ++i) {
          try {
            ChoiceProbabilities(Row(rewards, i), beta,
                                {out.mutable_data() + static_cast<std::size_t>(i) * k, k});
          } catch (const InvalidInput& e) {
            if (rewards.ndim() == 1) throw;
            ThrowInvalid("rewards[{}]: {}", i, e.what());
          }
        }
        return out;
      },
      py::arg("rewards"), py::arg("beta") = 1.0,
      "Luce-Shepard choice probabilities P(a_k) = exp(beta r_k) / sum_j exp(beta r_j) of a\n"
      "candidate set (log-sum-exp; docs/method.md §1). rewards: [K] (reward units) or [N, K]\n"
      "(N candidate sets, one per row); beta: rationality (1 / reward units, >= 0).\n"
      "Returns an array of rewards' shape whose rows sum to 1.");
  m.def(
      "regret",
      [](py::handle rewards, py::handle executed, double beta) -> py::object {
        const auto a = Rewards(rewards);
        if (a.ndim() == 1)
          return RegretDict(ComputeRegret(Row(a, 0), ExecutedIndex(executed, "executed"), beta));
        py::dict out;
        const std::vector<const char*> names{"rm",     "grm",    "executed", "best",
                                             "r_exec", "r_best", "p_exec",   "p_best"};
        std::vector<py::list> columns(names.size());
        const std::vector<int> exec = ExecutedIndices(executed, a.shape(0));
        for (py::ssize_t i = 0; i < a.shape(0); ++i) {
          RegretResult r;
          try {
            r = ComputeRegret(Row(a, i), exec[i], beta);
          } catch (const InvalidInput& e) {
            ThrowInvalid("rewards[{}]: {}", i, e.what());
          }
          const py::dict row = RegretDict(r);
          for (std::size_t c = 0; c < names.size(); ++c) columns[c].append(row[names[c]]);
        }
        for (std::size_t c = 0; c < names.size(); ++c)
          out[names[c]] = py::array::ensure(columns[c]);
        return out;
      },
      py::arg("rewards"), py::arg("executed"), py::arg("beta") = 1.0,
      "Everything ComputeRegret finds for one replan (rewards [K], executed an index) or for\n"
      "N replans (rewards [N, K], executed [N]): a dict {rm, grm, executed, best, r_exec,\n"
      "r_best, p_exec, p_best} of numbers, or of arrays [N]. best = argmax_k r_k, ties to the\n"
      "lowest index.");
  m.def(
      "grm",
      [](py::handle rewards, py::handle executed, double beta) {
        return EachReplan(rewards, executed, beta,
                          [](const RegretResult& r) { return py::float_(r.grm); });
      },
      py::arg("rewards"), py::arg("executed"), py::arg("beta") = 1.0,
      "Generalized regret GRM = max_k P(a_k) - P(a_exec), P the Luce-Shepard rule with\n"
      "rationality beta, in [0, 1] (docs/method.md §1). rewards: [K] rewards of the candidates\n"
      "against the observed futures (reward units) with executed an index in [0, K), or\n"
      "[N, K] with executed [N]: a float, or an array [N].");
  m.def(
      "rm",
      [](py::handle rewards, py::handle executed) {
        return EachReplan(rewards, executed, 1.0,
                          [](const RegretResult& r) { return py::float_(r.rm); });
      },
      py::arg("rewards"), py::arg("executed"),
      "Canonical regret RM = max_k r_k - r_exec (reward units, >= 0; docs/method.md §1).\n"
      "rewards [K] with executed an index, or [N, K] with executed [N]: a float, or an\n"
      "array [N].");
  m.def(
      "trfd",
      [](py::handle predicted_rewards, double r_exec, double p) -> py::object {
        const auto a = AsFloat64(predicted_rewards, "predicted_rewards", {1}, {},
                                 "[n] predicted rewards (reward units)");
        const auto t = ComputeTrfd(Row(a, 0), r_exec, p);
        if (!t) return py::none();
        py::dict out;
        out["q"] = t->q;
        out["flagged"] = t->flagged;
        out["predicted"] = t->predicted;
        return out;
      },
      py::arg("predicted_rewards"), py::arg("r_exec"), py::arg("p") = kDefaultTrfdP,
      "TRFD of one replan (Farid et al. 2022; docs/method.md §4.3): q = the fraction of the\n"
      "executed plan's predicted rewards [n] strictly greater than its realised reward r_exec,\n"
      "flagged when q > 1 - p (0 < p < 1). Returns {q, flagged, predicted}, or None when\n"
      "predicted_rewards is empty.");
  m.def("_overlap", [](const std::vector<std::size_t>& a, const std::vector<std::size_t>& b) {
    return Overlap(a, b);
  });
  m.def(
      "spearman",
      [](py::handle x_obj, py::handle y_obj) {
        const auto x = AsFloat64(x_obj, "x", {1}, {}, "[n] values");
        const auto y = AsFloat64(y_obj, "y", {1}, {}, "[n] values");
        return SpearmanCorrelation(Row(x, 0), Row(y, 0));
      },
      py::arg("x"), py::arg("y"),
      "Spearman rank correlation of x [n] and y [n] (ties take the average rank; pairs with a\n"
      "NaN dropped). NaN when fewer than 2 pairs remain or a ranking is constant.");
  BindDisplacement(m);
}

}  // namespace hindsight::python

PYBIND11_MODULE(_hindsight, m) {
  namespace hp = hindsight::python;
  m.doc() = "hindsight's C++ core (docs/python.md); import the package `hindsight`.";
  m.attr("__version__") = HINDSIGHT_VERSION;
  hp::BindErrors(m);
  hp::BindMetrics(m);
  hp::BindScenes(m);
  hp::BindScoring(m);
}
