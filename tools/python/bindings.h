// The native half of the Python package `gridppo` (module gridppo._gridppo): each Register* adds one concept's
// classes and functions; the pure-Python half (tools/python/gridppo/) wraps them into gymnasium's and SB3's shapes.
//
//   module.cc      errors: every C++ exception -> ppo::ClassifyError -> a Python exception type
//   vector_env.cc  _VectorEnv: engine::BatchedEnv behind numpy buffers (autoreset, terminal obs, views)
//   training.cc    train / evaluate / load_checkpoint / _Policy, on the library's run loop and LoadPolicy
//
// Threading: Python calls arrive with the GIL held; the long calls (stepping, training) release it.
#pragma once

#include <pybind11/pybind11.h>

namespace gridppo::python {

void RegisterVectorEnv(pybind11::module_& m);
void RegisterTraining(pybind11::module_& m);

// Raises FileNotFoundError naming `what` and the path unless it exists (a file or a directory).
void RequirePath(const std::string& path, const char* what);

}  // namespace gridppo::python
