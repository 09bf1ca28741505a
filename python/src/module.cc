// gridrl._core: the power flow (Circuit) and the PV-control environments (VectorEnv) for
// Python. gridrl::Error, the one exception the library throws for bad input and failed
// computations, becomes gridrl.Error with the same message (file:line first when known).
#include <nlohmann/json.hpp>
#include <string>

#include "bindings.h"
#include "common/error.h"

namespace gridrl::python {

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

py::array_t<double, py::array::c_style> checked_doubles(const py::handle& value,
                                                        const std::string& name,
                                                        const std::vector<py::ssize_t>& shape,
                                                        bool require_finite) {
  py::array raw = py::array::ensure(value);
  if (!raw) throw py::type_error(name + " must be a NumPy array (or array-like) of floats");
  if (raw.dtype().kind() != 'f') {
    throw py::type_error(name + " must have a floating dtype (float64 or float32), not " +
                         std::string(py::str(raw.dtype())));
  }
  std::vector<py::ssize_t> got(raw.shape(), raw.shape() + raw.ndim());
  if (got != shape) {
    throw py::value_error(name + " must have shape " + shape_text(shape) + ", got shape " +
                          shape_text(got));
  }
  const py::ssize_t size = raw.size();
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
  if (!require_finite) return a;
  const double* d = a.data();
  for (py::ssize_t i = 0; i < size; ++i) {
    if (!std::isfinite(d[i])) {
      throw py::value_error(name + " holds a non-finite value (" + std::to_string(d[i]) +
                            ") at flat index " + std::to_string(i));
    }
  }
  return a;
}

problem::ProblemSettings settings_from_json(const std::string& text) {
  // A named defaults object rather than problem_from_json's default argument: GCC 12 warns
  // (-Wmaybe-uninitialized, a false positive) on that temporary's strings when inlined.
  const problem::ProblemSettings defaults;
  try {
    problem::ProblemSettings p = problem::problem_from_json(nlohmann::json::parse(text), defaults);
    problem::check(p);
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw py::value_error(std::string("bad environment settings: ") + e.what());
  }
}

}  // namespace gridrl::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() = "gridrl: OpenDSS-exact three-phase power flow and PV-inverter control environments";
  static py::exception<gridrl::Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const gridrl::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  gridrl::python::register_circuit(m);
  gridrl::python::register_vector_env(m);
  gridrl::python::register_evaluate(m);
  m.def(
      "settings_schema", [] { return gridrl::problem::settings_schema().dump(); },
      "The problem's settings as JSON: [{key, default, help, flag}, ...] (problem/problem.h)");
}
