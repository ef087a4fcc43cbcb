#pragma once
// The pieces of the Python module, one per C++ layer they expose.
#include <pybind11/pybind11.h>

namespace laxray {

void py_bind_types(pybind11::module_& m);     // Observation, PushAction (py_types.cpp)
void py_bind_env(pybind11::module_& m);       // Env, BatchEnv (py_env.cpp)
void py_bind_policies(pybind11::module_& m);  // perceptions, policies, candidates (py_policies.cpp)
void py_bind_bench(pybind11::module_& m);     // bench(), Python policies (py_bench.cpp)
void py_bind_compare(pybind11::module_& m);   // compare(), compare_markdown() (py_compare.cpp)

}  // namespace laxray
