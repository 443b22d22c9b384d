// The `molten` Python module: scenes, simulations stepped from Python with numpy views of the
// particle arrays, the seed field evaluated on host arrays, and cache frames. See docs/python.md.
#include "bindings.h"

#ifndef MOLTEN_VERSION
#define MOLTEN_VERSION "dev"
#endif

PYBIND11_MODULE(molten, m) {
  namespace mp = molten::python;
  m.doc() = "molten: viscous and lava particle fluids (Clavet 2005, seed field) from Python";
  m.attr("__version__") = MOLTEN_VERSION;
  static pybind11::exception<mp::MoltenError> error(m, "Error", PyExc_ValueError);
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mp::MoltenError& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  mp::bindScene(m);
  mp::bindSimulation(m);
  mp::bindField(m);
  mp::bindCache(m);
}
