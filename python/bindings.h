#pragma once
// Shared pieces of the `molten` Python module (pybind11). Each binding file adds one group of
// classes/functions to the module; errors from the library become molten.Error (a ValueError)
// carrying the library's one-line message.
#include <stdexcept>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "core/result.h"

namespace molten::python {

namespace py = pybind11;

/// Thrown by the bindings, translated to molten.Error.
struct MoltenError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Unwraps a Result or throws MoltenError with its message.
template <class T>
T unwrap(Result<T> r) {
  if (!r) throw MoltenError(r.error().message);
  return std::move(r).value();
}
inline void check(const Status& s) {
  if (!s) throw MoltenError(s.error().message);
}

void bindScene(py::module_& m);       // scene_binding.cpp: Scene, load_scene, parse_scene
void bindSimulation(py::module_& m);  // simulation_binding.cpp: Simulation
void bindField(py::module_& m);       // field_binding.cpp: SeedField, read_frame
void bindCache(py::module_& m);       // cache_binding.cpp: read_cache_frame, mesh_cache

}  // namespace molten::python
