// molten.SeedField: the seed's field node (models/seed_field.h) evaluated on arrays a host passes in,
// as Maya called its MPxFieldNode; and molten.read_frame for cache frames.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "io/ply.h"
#include "models/seed_field.h"

namespace molten::python {
namespace {

using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// The field plus the host's gravity (the field adds gravity_scale of it, seed line 27).
struct PyField {
  SeedField<3> field;
  Vec3 gravity;
};

/// The keywords are the scene files' seed_field keys (seedFieldKeys()), plus the host's fps and gravity.
SeedFieldSettings settingsFrom(const py::kwargs& kw) {
  SeedFieldSettings s;
  for (auto [key, item] : kw) {
    const std::string name = py::str(key);
    if (name == "gravity") continue;
    if (name == "fps") {
      s.fps = item.cast<double>();
      continue;
    }
    const auto& table = seedFieldKeys();
    const auto f = std::find_if(table.begin(), table.end(), [&](const auto& k) { return name == k.key; });
    if (f == table.end()) throw MoltenError("SeedField: unknown parameter '" + name + "'");
    if (auto* d = std::get_if<double SeedFieldSettings::*>(&f->target)) s.*(*d) = item.cast<double>();
    else if (auto* i = std::get_if<int SeedFieldSettings::*>(&f->target)) s.*(*i) = item.cast<int>();
    else if (auto* b = std::get_if<bool SeedFieldSettings::*>(&f->target)) s.*(*b) = item.cast<bool>();
    else if (auto* c = std::get_if<ChoiceField<SeedFieldSettings>>(&f->target)) {
      const std::string value = item.cast<std::string>();
      const auto at = std::find(c->names.begin(), c->names.end(), value);
      if (at == c->names.end())
        throw MoltenError(fmt::format("SeedField: {} must be one of \"{}\", got \"{}\"", name,
                                      fmt::join(c->names, "\", \""), value));
      c->set(s, int(at - c->names.begin()));
    }
  }
  check(validateSeedField(s));
  return s;
}

std::vector<Vec3> triples(const InArray& a, std::size_t n, const char* what) {
  if (a.ndim() != 2 || std::size_t(a.shape(0)) != n || a.shape(1) != 3)
    throw MoltenError(fmt::format("SeedField.evaluate: {} must have shape ({}, 3)", what, n));
  std::vector<Vec3> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) out[i][k] = a.data()[3 * i + k];
    if (!isFinite(out[i])) throw MoltenError(fmt::format("SeedField.evaluate: {}[{}] is not finite", what, i));
  }
  return out;
}

std::vector<double> scalars(const InArray& a, std::size_t n, const char* what, double lo, bool strict) {
  if (a.ndim() != 1 || std::size_t(a.shape(0)) != n)
    throw MoltenError(fmt::format("SeedField.evaluate: {} must have shape ({},)", what, n));
  std::vector<double> out(a.data(), a.data() + n);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(out[i]) || (strict ? !(out[i] > lo) : !(out[i] >= lo)))
      throw MoltenError(fmt::format("SeedField.evaluate: {}[{}] = {} must be finite and {} {}", what, i, out[i],
                                    strict ? ">" : ">=", lo));
  return out;
}

py::array_t<double> evaluate(PyField& f, const InArray& x, const InArray& v, const InArray& m, const InArray& a,
                             double dt, int frame) {
  if (x.ndim() != 2) throw MoltenError("SeedField.evaluate: positions must have shape (N, 3)");
  const std::size_t n = std::size_t(x.shape(0));
  const auto px = triples(x, n, "positions"), pv = triples(v, n, "velocities");
  const auto pm = scalars(m, n, "masses", 0.0, true), pa = scalars(a, n, "ages", 0.0, false);
  if (!(std::isfinite(dt) && dt > 0.0)) throw MoltenError("SeedField.evaluate: dt must be finite and > 0");
  if (frame < 0) throw MoltenError("SeedField.evaluate: frame must be >= 0");
  std::vector<Vec3> forces(n);
  {
    py::gil_scoped_release release;
    f.field.evaluate(FieldParticles<3>{px, pv, pm, pa, {}}, f.gravity, dt, frame, forces);
  }
  py::array_t<double> out({py::ssize_t(n), py::ssize_t(3)});
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) o[3 * i + k] = forces[i][k];
  return out;
}

py::dict readFrame(const std::string& path) {
  ParticleFrame frame = unwrap(readPly(path));
  py::dict d;
  for (PlyColumn& c : frame.columns) {
    if (c.integer) d[py::str(c.name)] = py::array_t<std::uint32_t>(py::ssize_t(c.ids.size()), c.ids.data());
    else d[py::str(c.name)] = py::array_t<float>(py::ssize_t(c.values.size()), c.values.data());
  }
  return d;
}

}  // namespace

void bindField(py::module_& m) {
  py::class_<PyField>(m, "SeedField",
                      "The seed's field node (Camarda & Johnson 2015, Alg. 1), corrected or literal reading.\n"
                      "Keyword parameters as in scene files' seed_field model (radius, viscosity, beta, ...),\n"
                      "mode='corrected'|'literal', gravity=(gx, gy, gz) in m/s^2 (default (0, 0, -9.81)).")
      .def(py::init([](const py::kwargs& kw) {
        Vec3 g{{0.0, 0.0, -9.81}};
        if (kw.contains("gravity")) {
          const auto list = kw["gravity"].cast<std::vector<double>>();
          if (list.size() != 3) throw MoltenError("SeedField: gravity must have 3 components");
          g = Vec3{{list[0], list[1], list[2]}};
        }
        return new PyField{SeedField<3>(settingsFrom(kw)), g};
      }))
      .def("evaluate", &evaluate, py::arg("positions"), py::arg("velocities"), py::arg("masses"), py::arg("ages"),
           py::arg("dt"), py::arg("frame"),
           "Forces (N, 3) in N on each particle: positions (N,3) m, velocities (N,3) m/s, masses (N,) kg > 0,\n"
           "ages (N,) s >= 0, dt s > 0 (the host's step), frame >= 0. Inputs are copied; float32 is accepted.")
      .def_property_readonly("radius", [](const PyField& f) { return f.field.settings().radius; })
      .def_property_readonly("mode", [](const PyField& f) {
        return f.field.settings().mode == SeedFieldMode::Literal ? "literal" : "corrected";
      });
  m.def("read_frame", &readFrame, py::arg("path"),
        "Reads a cache frame (binary PLY) into a dict of numpy arrays: x y z vx vy vz age (float32), id (uint32),\n"
        "and every model attribute (temperature, viscosity, ...).");
}

}  // namespace molten::python
