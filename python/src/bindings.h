// The pieces of the Python module gridrl._core, one registration function per file.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>
#include <vector>

#include "problem/problem.h"

namespace gridrl::python {

namespace py = pybind11;

void register_circuit(py::module_& m);
void register_vector_env(py::module_& m);
void register_evaluate(py::module_& m);

// "(2, 193, 2)"
std::string shape_text(const std::vector<py::ssize_t>& shape);

// A JSON object of problem settings (problem/problem.h's mapping, the keys of policy.json's
// "problem"), checked; malformed JSON or a bad field is a ValueError, a bad value gridrl.Error.
problem::ProblemSettings settings_from_json(const std::string& text);

// A C-contiguous float64 array `name` of exactly `shape` and (unless `require_finite` is false:
// the caller checks and names the values itself) every one finite, or a Python exception saying
// which (TypeError for a non-float dtype, ValueError for the rest).
// float32 input is converted (one copy); integers are refused rather than silently cast, since
// an integer action array is almost always a mistake in the caller's policy.
py::array_t<double, py::array::c_style> checked_doubles(const py::handle& value,
                                                        const std::string& name,
                                                        const std::vector<py::ssize_t>& shape,
                                                        bool require_finite = true);

}  // namespace gridrl::python
