// molten.Simulation: a running scene stepped from Python. Particle arrays are returned as numpy
// views of the ParticleSet's own memory (no copy); a view is valid until the next call that may
// add, remove or reorder particles (step, advance_frame) — copy it (np.array(view)) to keep it.
// Each view holds a reference to the Simulation, so the Simulation outlives its views.
#include <cmath>
#include <memory>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "bindings.h"
#include "io/ply.h"
#include "sim/simulation.h"

namespace molten::python {
namespace {

/// The dimension-erased simulation a Python object owns.
struct PySimulation {
  std::variant<std::unique_ptr<Simulation<2>>, std::unique_ptr<Simulation<3>>> sim;

  explicit PySimulation(const Scene& scene) {
    if (scene.dimension == 2) sim = std::make_unique<Simulation<2>>(scene);
    else sim = std::make_unique<Simulation<3>>(scene);
  }
  template <class F>
  decltype(auto) visit(F&& f) { return std::visit([&](auto& s) -> decltype(auto) { return f(*s); }, sim); }
};

template <int D>
constexpr int dimensionOf(const Simulation<D>&) { return D; }

/// A numpy view of n rows of `cols` T values at data, kept alive by owner.
template <class T>
py::array view(T* data, std::size_t n, std::size_t cols, const py::object& owner, bool writeable = true) {
  std::vector<py::ssize_t> shape{py::ssize_t(n)}, strides{py::ssize_t(sizeof(T) * cols)};
  if (cols > 1) {
    shape.push_back(py::ssize_t(cols));
    strides.push_back(py::ssize_t(sizeof(T)));
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

template <class T>
using InArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// Checks a numpy array's shape against (n[, cols]) and names the offending setter.
template <class T>
void checkShape(const InArray<T>& a, std::size_t n, std::size_t cols, const char* what) {
  const bool ok = cols > 1 ? (a.ndim() == 2 && std::size_t(a.shape(0)) == n && std::size_t(a.shape(1)) == cols)
                           : (a.ndim() == 1 && std::size_t(a.shape(0)) == n);
  if (!ok) {
    std::string got;
    for (py::ssize_t k = 0; k < a.ndim(); ++k) got += fmt::format("{}{}", k ? ", " : "", a.shape(k));
    throw MoltenError(fmt::format("Simulation.{}: expected shape ({}{}), got ({}{})", what, n,
                                  cols > 1 ? fmt::format(", {}", cols) : std::string(","), got,
                                  a.ndim() == 1 ? "," : ""));
  }
}

/// The engine never holds a non-finite value: a setter refuses one, naming the first.
template <class T>
void checkFinite(const T* p, std::size_t count, std::size_t cols, const char* what) {
  if constexpr (std::is_floating_point_v<T>)
    for (std::size_t k = 0; k < count; ++k)
      if (!std::isfinite(p[k]))
        throw MoltenError(fmt::format("Simulation.{}: row {} is not finite ({})", what, k / cols, double(p[k])));
}

template <int D>
void setVectors(std::span<Vec<D>> dst, const InArray<double>& a, const char* what) {
  checkShape(a, dst.size(), D, what);
  const double* p = a.data();
  checkFinite(p, dst.size() * D, D, what);
  for (std::size_t i = 0; i < dst.size(); ++i)
    for (int k = 0; k < D; ++k) dst[i][k] = p[D * i + k];
}

/// positive: every value must be > 0 (masses: the pair shares divide by m_i + m_j).
template <class T>
void setScalars(std::span<T> dst, const InArray<T>& a, const char* what, bool positive) {
  checkShape(a, dst.size(), 1, what);
  checkFinite(a.data(), dst.size(), 1, what);
  for (std::size_t k = 0; positive && k < dst.size(); ++k)
    if (!(a.data()[k] > T(0))) throw MoltenError(fmt::format("Simulation.{}: row {} is not > 0 ({})", what, k, double(a.data()[k])));
  std::copy(a.data(), a.data() + dst.size(), dst.begin());
}

/// The frame report under the manifest's names (frameReportJson), as Python numbers and booleans.
py::dict frameDict(const FrameReport& f) {
  py::dict d;
  const nlohmann::json report = frameReportJson(f);  // items() of a temporary would dangle
  for (const auto& [key, value] : report.items()) {
    if (value.is_boolean()) d[py::str(key)] = value.get<bool>();
    else if (value.is_number_float()) d[py::str(key)] = value.get<double>();
    else d[py::str(key)] = value.get<long long>();
  }
  return d;
}

py::array attributeView(py::object self, const std::string& name) {
  return self.cast<PySimulation&>().visit([&](auto& s) {
    auto values = s.particles().attribute(name);
    if (values.empty() && s.particles().size() > 0) {
      std::string known;
      for (const Attribute& a : s.particles().attributes()) known += (known.empty() ? "" : ", ") + a.name;
      throw py::key_error(fmt::format("no particle attribute '{}' (have: {})", name, known.empty() ? "none" : known));
    }
    return view(values.data(), values.size(), 1, self);
  });
}

void writeFrame(PySimulation& ps, const std::string& path) {
  ps.visit([&](auto& s) {
    ParticleFrame frame = frameFromParticles(s.particles());
    frame.comments.push_back(fmt::format("frame {}", s.frame()));
    frame.comments.push_back(fmt::format("time {}", s.time()));
    check(writePly(path, frame));
  });
}

using PyClass = py::class_<PySimulation>;

/// A read-write (N, D) float64 property over the span access(sim) returns.
template <class Access>
void defVectors(PyClass& c, const char* name, Access access, const char* doc) {
  c.def_property(name,
      [access](py::object self) {
        return self.cast<PySimulation&>().visit([&](auto& s) {
          auto x = access(s);
          return view(x.empty() ? nullptr : x[0].c, x.size(), dimensionOf(s), self);
        });
      },
      [access, name](PySimulation& ps, const InArray<double>& a) {
        ps.visit([&](auto& s) { setVectors(access(s), a, name); });
      },
      doc);
}

/// A read-write (N,) property of T over the span access(sim) returns.
template <class T, class Access>
void defScalars(PyClass& c, const char* name, Access access, const char* doc, bool positive = false) {
  c.def_property(name,
      [access](py::object self) {
        return self.cast<PySimulation&>().visit([&](auto& s) {
          auto a = access(s);
          return view(a.data(), a.size(), 1, self);
        });
      },
      [access, name, positive](PySimulation& ps, const InArray<T>& a) {
        ps.visit([&](auto& s) { setScalars(access(s), a, name, positive); });
      },
      doc);
}

void bindStepping(PyClass& c) {
  c.def(py::init<const Scene&>(), py::arg("scene"))
      .def("advance_frame", [](PySimulation& s) {
             FrameReport f;
             { py::gil_scoped_release release; f = s.visit([](auto& sim) { return sim.advanceFrame(); }); }
             return frameDict(f);
           }, "Advances one frame (the scene's substeps); invalidates array views. Returns the frame report.")
      .def("step", [](PySimulation& s, double dt) {
             if (!(dt > 0.0 && std::isfinite(dt))) throw MoltenError("Simulation.step: dt must be finite and > 0");
             py::gil_scoped_release release;
             s.visit([&](auto& sim) { sim.step(dt); });
           }, py::arg("dt"), "One step of dt seconds (emit, model, age, domain); invalidates array views.")
      .def("state_hash", [](PySimulation& s) { return s.visit([](auto& sim) { return stateHash(sim.particles()); }); },
           "FNV-1a hash of positions and velocities (molten::stateHash), as in the run manifest.")
      .def("write_frame", &writeFrame, py::arg("path"), "Writes the particles as a cache PLY frame.")
      .def_property_readonly("dimension", [](PySimulation& s) { return s.visit([](auto& sim) { return dimensionOf(sim); }); })
      .def_property_readonly("time", [](PySimulation& s) { return s.visit([](auto& sim) { return sim.time(); }); })
      .def_property_readonly("frame", [](PySimulation& s) { return s.visit([](auto& sim) { return sim.frame(); }); })
      .def_property_readonly("steps", [](PySimulation& s) { return s.visit([](auto& sim) { return sim.steps(); }); })
      .def("__len__", [](PySimulation& s) { return s.visit([](auto& sim) { return sim.particles().size(); }); });
}

void bindArrays(PyClass& c) {
  defVectors(c, "positions", [](auto& s) { return s.particles().positions(); },
             "(N, D) float64 view, m; assigning copies an (N, D) array in");
  defVectors(c, "velocities", [](auto& s) { return s.particles().velocities(); }, "(N, D) float64 view, m/s");
  defScalars<float>(c, "ages", [](auto& s) { return s.particles().ages(); }, "(N,) float32 view, s since emission");
  defScalars<double>(c, "masses", [](auto& s) { return s.particles().masses(); }, "(N,) float64 view, kg, > 0", true);
  c.def_property_readonly("ids", [](py::object self) {
    return self.cast<PySimulation&>().visit([&](auto& s) {
      auto a = s.particles().ids();
      return view(const_cast<std::uint32_t*>(a.data()), a.size(), 1, self, false);
    });
  }, "(N,) uint32 read-only view of the stable particle ids");
  c.def("attribute", &attributeView, py::arg("name"), "View of a named float32 attribute (KeyError if absent).")
      .def("add_attribute", [](py::object self, const std::string& name, float value) {
             if (!std::isfinite(value))
               throw MoltenError(fmt::format("Simulation.add_attribute: the default of '{}' is not finite ({})", name, value));
             self.cast<PySimulation&>().visit([&](auto& s) { s.particles().addAttribute(name, value); });
             return attributeView(self, name);
           }, py::arg("name"), py::arg("default") = 0.0f, "Adds (or returns) a float32 attribute; returns its view.")
      .def_property_readonly("attribute_names", [](PySimulation& s) {
        return s.visit([](auto& sim) {
          py::list names;
          for (const Attribute& a : sim.particles().attributes()) names.append(a.name);
          return names;
        });
      });
}

}  // namespace

void bindSimulation(py::module_& m) {
  PyClass c(m, "Simulation", "A running scene (own particle set, colliders, emitters, model).");
  bindStepping(c);
  bindArrays(c);
}

}  // namespace molten::python
