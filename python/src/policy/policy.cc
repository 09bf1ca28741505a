// gridrl._policy: a trained policy directory (gridrl train --out DIR) as a Python object with
// act(obs) -> actions on batched observations, wrapping rl::PolicyController, the controller of
// `gridrl evaluate --controller policy:DIR`. A module of its own, built only with
// GRIDRL_WITH_TORCH, so that gridrl._core stays Torch-free; gridrl.Policy imports it lazily.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "problem/problem.h"
#include "rl/policy_controller.h"

namespace gridrl::python {
namespace {

namespace py = pybind11;

class Policy {
 public:
  explicit Policy(const std::string& dir) : policy_(std::make_unique<rl::PolicyController>(dir)) {}

  std::string name() const { return policy_->name(); }
  const std::vector<std::string>& load_names() const { return policy_->load_names(); }
  py::ssize_t num_agents() const { return static_cast<py::ssize_t>(load_names().size()); }
  // The problem settings it was trained with (policy.json's "problem"), as JSON text.
  std::string problem_json() const { return problem::to_json(policy_->settings().problem).dump(); }

  // obs (num_envs, n_agents, 2) float64 (float32 converted) -> the mean actions, same shape.
  py::array_t<double> act(const py::handle& value) const {
    if (!py::isinstance<py::array>(value)) {
      throw py::type_error("obs must be a NumPy array of shape (num_envs, " +
                           std::to_string(num_agents()) + ", 2)");
    }
    const auto raw = py::reinterpret_borrow<py::array>(value);
    if (raw.dtype().kind() != 'f') {
      throw py::type_error("obs must be a float array, not " +
                           py::str(raw.dtype()).cast<std::string>());
    }
    const auto obs = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
    const py::ssize_t n = num_agents();
    if (obs.ndim() != 3 || obs.shape(1) != n || obs.shape(2) != 2) {
      std::string shape = "(";
      for (py::ssize_t i = 0; i < raw.ndim(); ++i) {
        shape += (i ? ", " : "") + std::to_string(raw.shape(i));
      }
      shape += raw.ndim() == 1 ? ",)" : ")";
      throw py::value_error("obs must have shape (num_envs, " + std::to_string(n) +
                            ", 2) for this policy's " + std::to_string(n) + " agents, not " +
                            shape);
    }
    const py::ssize_t envs = obs.shape(0);
    const double* in = obs.data();
    for (py::ssize_t i = 0; i < obs.size(); ++i) {
      if (!std::isfinite(in[i])) throw py::value_error("obs has non-finite values");
    }
    py::array_t<double> out({envs, n, py::ssize_t{2}});
    double* o = out.mutable_data();
    {
      py::gil_scoped_release release;
      for (py::ssize_t e = 0; e < envs; ++e) policy_->mean_action(in + e * 2 * n, o + e * 2 * n);
    }
    return out;
  }

 private:
  std::unique_ptr<rl::PolicyController> policy_;
};

}  // namespace
}  // namespace gridrl::python

PYBIND11_MODULE(_policy, m) {
  namespace py = pybind11;
  using gridrl::python::Policy;
  m.doc() = "gridrl._policy: trained policies (gridrl train --out DIR) as controllers; needs Torch";
  // gridrl::Error becomes gridrl.Error, the exception of gridrl._core.
  static py::handle error = py::object(py::module_::import("gridrl._core").attr("Error")).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const gridrl::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  py::class_<Policy>(m, "Policy")
      .def(py::init<const std::string&>(), py::arg("dir"))
      .def_property_readonly("name", &Policy::name)
      .def_property_readonly("load_names", &Policy::load_names)
      .def_property_readonly("num_agents", &Policy::num_agents)
      .def_property_readonly("problem_json", &Policy::problem_json)
      .def("act", &Policy::act, py::arg("obs"));
}
