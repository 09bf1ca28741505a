// gridrl._core.evaluate and simulate: control::evaluate and control::simulate, the figures of
// `gridrl evaluate` and `gridrl simulate`, from Python, for a baseline by name or for a Python
// policy acting on the environment's observations.
#include "control/evaluate.h"

#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bindings.h"
#include "common/error.h"
#include "control/baselines.h"
#include "control/comparison.h"
#include "control/simulation.h"
#include "control/stability.h"
#include "env/action_check.h"
#include "env/pv_env.h"
#include "oracle/oracle_controller.h"
#include "problem/evaluation_json.h"
#include "problem/problem.h"
#include "problem/simulation_json.h"

namespace gridrl::python {
namespace {

// A policy written in Python: act(obs) with obs shaped (1, n, 2) returns incremental actions
// of the same shape, applied through the environment's integral controller as a learned
// policy's are. Called with the GIL taken for the call only; evaluate runs without it.
class PythonPolicy : public control::Controller {
 public:
  explicit PythonPolicy(py::object policy) : policy_(std::move(policy)) {
    py::gil_scoped_acquire gil;
    act_ = py::hasattr(policy_, "act") ? policy_.attr("act") : policy_;
    if (!PyCallable_Check(act_.ptr())) {
      throw py::type_error("controller must be a baseline name, or have act(obs) / be callable");
    }
    name_ = py::hasattr(policy_, "name") ? py::str(policy_.attr("name")).cast<std::string>()
                                         : std::string("python");
  }
  ~PythonPolicy() override {
    py::gil_scoped_acquire gil;
    act_ = py::object();
    policy_ = py::object();
  }

  std::string name() const override { return name_; }
  bool incremental() const override { return true; }
  void act(const env::PvEnv&, double*, double*) override {}

  void reset(const env::PvEnv&) override {
    py::gil_scoped_acquire gil;
    if (py::hasattr(policy_, "reset")) policy_.attr("reset")();
  }

  void act_incremental(const env::PvEnv& env, double* actions) override {
    call(env, env.observation().data(), actions);
  }

  // Measured as a learned policy's are (control::incremental_policy_slopes), which takes the
  // policy to be local: each agent's action a function of its own observation.
  bool loop_slopes(const env::PvEnv& env, control::LoopSlopes* out) const override {
    *out = control::incremental_policy_slopes(
        env, [&](const double* obs, double* actions) { call(env, obs, actions); });
    return true;
  }

 private:
  void call(const env::PvEnv& env, const double* observation, double* actions) const {
    py::gil_scoped_acquire gil;
    const py::ssize_t n = env.num_agents();
    py::array_t<double> obs({py::ssize_t{1}, n, py::ssize_t{2}});
    std::copy(observation, observation + 2 * n, obs.mutable_data());
    auto a = checked_doubles(act_(obs), "the controller's actions", {1, n, 2}, false);
    const std::string bad = env::non_finite_action(env, a.data());
    if (!bad.empty())
      throw py::value_error("the controller's actions hold a non-finite value: " + bad);
    std::copy(a.data(), a.data() + 2 * n, actions);
  }

  py::object policy_, act_;
  std::string name_;
};

std::unique_ptr<control::Controller> make_controller(const py::object& controller,
                                                     const std::string& priority) {
  if (py::isinstance<py::str>(controller)) {
    if (controller.cast<std::string>() == "oracle") return nullptr;  // made with the env
    control::BaselineOptions bo;
    bo.priority = control::parse_priority(priority);
    return control::make_baseline(controller.cast<std::string>(), bo);
  }
  return std::make_unique<PythonPolicy>(controller);
}

std::string evaluate(const std::string& settings_json, const py::object& controller, int episodes,
                     std::uint64_t seed, const std::string& priority) {
  if (episodes < 1) throw py::value_error("episodes must be at least 1");
  const problem::ProblemSettings p = settings_from_json(settings_json);
  std::unique_ptr<control::Controller> c = make_controller(controller, priority);
  py::gil_scoped_release release;
  env::PvEnv env(problem::build_instance(p));
  if (!c) c = std::make_unique<oracle::OracleController>(&env);
  control::EvaluationOptions eo;
  eo.episodes = episodes;
  eo.seed = seed;
  const control::EvaluationResult r = control::evaluate(&env, c.get(), eo);
  nlohmann::json j = problem::evaluation_json(r, p, episodes, seed);
  if (const auto* oc = dynamic_cast<const oracle::OracleController*>(c.get())) {
    j["oracle"] = oracle::to_json(oc->stats());
  }
  std::string out = j.dump();
  c.reset();  // a Python policy lets go of its objects with the GIL (its destructor takes it)
  return out;
}

// gridrl.simulate: control::simulate over a period of the load data (docs/simulate.md).
std::string simulate(const std::string& settings_json, const py::object& controller,
                     double start_hours, double hours, double step_s, int control_steps,
                     const std::string& regulators, bool settled_start, double cloud_minutes,
                     std::uint64_t seed, double measurement_noise_pu, double load_scale,
                     double outage_fraction, double outage_hours, const std::string& priority) {
  const problem::ProblemSettings p = settings_from_json(settings_json);
  control::SimulationOptions so;
  so.start_hours = start_hours;
  so.hours = hours;
  so.step_s = step_s;
  so.control_steps = control_steps;
  so.regulators = control::parse_regulator_mode(regulators);
  so.settled_start = settled_start;
  so.cloud_tau_s = 60 * cloud_minutes;
  so.seed = seed;
  so.measurement_noise_pu = measurement_noise_pu;
  so.load_scale = load_scale;
  so.outage_fraction = outage_fraction;
  so.outage_hours = outage_hours;
  (void)control::simulation_steps(so);  // bad periods fail before the set-up
  std::unique_ptr<control::Controller> c = make_controller(controller, priority);
  py::gil_scoped_release release;
  env::PvEnv env(problem::build_instance(p));
  if (!c) c = std::make_unique<oracle::OracleController>(&env);
  const control::SimulationResult r = control::simulate(&env, c.get(), so);
  std::string out = problem::simulation_json(r, p, so).dump();
  c.reset();  // with the GIL, as in evaluate
  return out;
}

}  // namespace

void register_evaluate(py::module_& m) {
  m.def("simulate", &simulate, py::arg("settings_json"), py::arg("controller"),
        py::arg("start_hours"), py::arg("hours"), py::arg("step_s"), py::arg("control_steps"),
        py::arg("regulators"), py::arg("settled_start"), py::arg("cloud_minutes"), py::arg("seed"),
        py::arg("measurement_noise_pu"), py::arg("load_scale"), py::arg("outage_fraction"),
        py::arg("outage_hours"), py::arg("priority"));
  m.def("evaluate", &evaluate, py::arg("settings_json"), py::arg("controller"),
        py::arg("episodes") = 10, py::arg("seed") = 1, py::arg("priority") = "reactive");
  m.def("baseline_names", &control::baseline_names);
  m.def("optimality_gap", &control::optimality_gap, py::arg("reward"), py::arg("oracle_reward"),
        py::arg("mppt_reward"),
        "(R_oracle - R) / (R_oracle - R_MPPT); None when MPPT is already optimal");
  m.def("energy_vs_oracle", &control::energy_vs_oracle, py::arg("curtailment_fraction"),
        py::arg("oracle_curtailment_fraction"),
        "Energy delivered over the oracle's; None when the oracle delivered nothing");
}

}  // namespace gridrl::python
