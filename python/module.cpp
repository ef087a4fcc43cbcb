// The compiled core of the Python package `laxray` (laxray._core): a thin layer over the C++ API
// (engine/env.hpp, batch_env.hpp, policies/policy.hpp, bench/bench.hpp), not a second
// implementation. Observation images are NumPy views of the C++ buffers (no copies); the GIL is
// released around every C++ loop and taken only inside a Python policy's decide().
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "laxray/base/observation.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "laxray's compiled core: the engine, perceptions, policies and bench (use the package "
      "`laxray`, which re-exports every name)";
  m.attr("__version__") = LAXRAY_VERSION;
  // the protocol's defaults (base/observation.hpp), for the Python environments' signatures
  m.attr("DEFAULT_MAX_ACTIONS") = laxray::kDefaultMaxActions;
  m.attr("DEFAULT_REVEAL") = laxray::kDefaultReveal;
  laxray::py_bind_types(m);
  laxray::py_bind_env(m);
  laxray::py_bind_policies(m);
  laxray::py_bind_bench(m);
  laxray::py_bind_compare(m);
}
