// gridppo._gridppo: the exception family (one Python type per ppo::ErrorKind), then every concept's bindings.
#include <pybind11/pybind11.h>

#include <filesystem>
#include <string>

#include "ppo/errors.h"
#include "tools/python/bindings.h"

namespace py = pybind11;

namespace gridppo::python {

void RequirePath(const std::string& path, const char* what) {
  if (!std::filesystem::exists(path)) {
    const std::string msg = std::string("no ") + what + " at " + path;
    PyErr_SetString(PyExc_FileNotFoundError, msg.c_str());
    throw py::error_already_set();
  }
}

}  // namespace gridppo::python

PYBIND11_MODULE(_gridppo, m) {
  m.doc() = "gridppo's native core: the batched Minigrid engine, the PPO/OPPO+ trainer and checkpoints.";
  // gridppo.Error is the root of the errors that are not plain ValueErrors; each also derives from the builtin a
  // Python user would catch (a file problem is an OSError, a diverged run an ArithmeticError).
  static py::exception<std::exception> error(m, "Error", PyExc_Exception);
  static py::handle file_error = PyErr_NewException("gridppo._gridppo.FileError",
                                                    py::make_tuple(error, py::handle(PyExc_OSError)).ptr(), nullptr);
  static py::handle write_error = PyErr_NewException("gridppo._gridppo.WriteError",
                                                     py::make_tuple(error, py::handle(PyExc_OSError)).ptr(), nullptr);
  static py::handle nonfinite_error = PyErr_NewException(
      "gridppo._gridppo.NonFiniteError", py::make_tuple(error, py::handle(PyExc_ArithmeticError)).ptr(), nullptr);
  m.attr("FileError") = file_error;
  m.attr("WriteError") = write_error;
  m.attr("NonFiniteError") = nonfinite_error;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (value_error, cast_error, ...) keep their types
    } catch (const std::exception& e) {
      using gridppo::ppo::ErrorKind;
      PyObject* type = nullptr;
      switch (gridppo::ppo::ClassifyError(e)) {
        case ErrorKind::kInput: type = PyExc_ValueError; break;
        case ErrorKind::kFile: type = file_error.ptr(); break;
        case ErrorKind::kWrite: type = write_error.ptr(); break;
        case ErrorKind::kNonFinite: type = nonfinite_error.ptr(); break;
        case ErrorKind::kRuntime: type = error.ptr(); break;
        case ErrorKind::kMemory: type = PyExc_MemoryError; break;
        case ErrorKind::kInternal: type = PyExc_RuntimeError; break;
      }
      PyErr_SetString(type, e.what());
    }
  });
  gridppo::python::RegisterVectorEnv(m);
  gridppo::python::RegisterTraining(m);
}
