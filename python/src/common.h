// What the translation units of the Python module `hindsight._hindsight`
// share (docs/python.md): the scene handle, NumPy views and shape checks.
// The module links the lean core libraries only (io, scoring, metrics, log),
// never LibTorch, so that a user's own torch cannot clash with ours.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "driving/log/deployment.h"

namespace hindsight::python {

namespace py = pybind11;

/// A scene as Python sees it: immutable, shared by every view of it (the
/// NumPy views of its arrays keep it alive), with where it came from.
struct Scene {
  std::shared_ptr<const Deployment> d;
  std::string origin;  ///< the store, file or "<dict>" it was read from (messages)
};

/// A read-only NumPy array over `data` (C order, `shape`), zero-copy: its
/// base holds `owner`, so the memory lives as long as the array does.
py::array ReadOnlyView(const py::dtype& dtype, const std::vector<py::ssize_t>& shape,
                       const void* data, std::shared_ptr<const void> owner);

/// A float64 array of `obj` (lists, tuples, any real dtype), C-contiguous.
/// Throws InvalidInput "<what>: expected <expected>, got shape (..)" unless its
/// number of dimensions is one of `ndims` and each dimension listed in `fixed`
/// (axis, size; axis counted from the end when negative) has that size.
py::array_t<double, py::array::c_style> AsFloat64(py::handle obj, const std::string& what,
                                                  std::vector<int> ndims,
                                                  std::vector<std::pair<int, py::ssize_t>> fixed,
                                                  const std::string& expected);

/// "(2, 3, 4)": the shape of `a` as Python writes it.
std::string ShapeText(const py::array& a);

// The parts of the module, one per translation unit.
void BindErrors(py::module_& m);   // module.cc: C++ exceptions -> hindsight.errors
void BindMetrics(py::module_& m);  // module.cc: the bare metric functions over arrays
void BindScenes(py::module_& m);   // scene.cc: Scene, Store, from_dict, write
void BindScoring(py::module_& m);  // score.cc: score, mine, compare, score files

}  // namespace hindsight::python
