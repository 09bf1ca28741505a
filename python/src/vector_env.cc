// gridrl._core.VectorEnv: the library's env::VectorEnv in Gymnasium 1.x's vector conventions
// (autoreset "next step": an environment whose episode ended is reset by the following step(),
// whose action for it is ignored and which returns the new episode's first observation with
// reward 0 and both flags false), stepped with the GIL released. This class only moves
// arrays: the environments, their stepping and their autoreset are env::VectorEnv's.
#include "env/vector_env.h"

#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "common/error.h"
#include "control/baselines.h"
#include "env/action_check.h"
#include "env/pv_env.h"
#include "problem/problem.h"

namespace gridrl::python {
namespace {

using Doubles = py::array_t<double, py::array::c_style>;
using Bools = py::array_t<bool, py::array::c_style>;

// What one step() returns, allocated (with the GIL held) before the envs run without it.
struct StepOutput {
  StepOutput(py::ssize_t envs, py::ssize_t agents)
      : obs({envs, agents, py::ssize_t{2}}),
        reward(envs),
        terminated(envs),
        truncated(envs),
        agent_rewards({envs, agents}),
        v_pu({envs, agents}),
        p_kw({envs, agents}),
        q_kvar({envs, agents}),
        p_env_kw({envs, agents}),
        violation({envs, agents}),
        failed(envs),
        stepped(envs),
        present(envs),
        hour(envs) {}

  Doubles obs, reward;
  Bools terminated, truncated;
  Doubles agent_rewards, v_pu, p_kw, q_kvar, p_env_kw;
  Bools violation, failed;
  Bools stepped, present;  // info masks: envs that took a step / every env
  py::array_t<std::int64_t> hour;

  py::dict info() const {
    // The keys are made once: building 16 str objects per step was a measurable share of the
    // boundary's cost. Leaked on purpose (never destroyed after the interpreter has gone).
    static const auto* keys = new std::array<py::str, 16>{py::str("agent_rewards"),
                                                          py::str("_agent_rewards"),
                                                          py::str("powerflow_failed"),
                                                          py::str("_powerflow_failed"),
                                                          py::str("v_pu"),
                                                          py::str("_v_pu"),
                                                          py::str("p_kw"),
                                                          py::str("_p_kw"),
                                                          py::str("q_kvar"),
                                                          py::str("_q_kvar"),
                                                          py::str("p_env_kw"),
                                                          py::str("_p_env_kw"),
                                                          py::str("violation"),
                                                          py::str("_violation"),
                                                          py::str("hour"),
                                                          py::str("_hour")};
    const py::object* values[8] = {&agent_rewards, &failed,   &v_pu,      &p_kw,
                                   &q_kvar,        &p_env_kw, &violation, &hour};
    const py::object* masks[8] = {&stepped, &stepped, &present, &present,
                                  &present, &present, &present, &present};
    py::dict d;
    for (size_t i = 0; i < 8; ++i) {
      if (PyDict_SetItem(d.ptr(), (*keys)[2 * i].ptr(), values[i]->ptr()) != 0 ||
          PyDict_SetItem(d.ptr(), (*keys)[2 * i + 1].ptr(), masks[i]->ptr()) != 0) {
        throw py::error_already_set();
      }
    }
    return d;
  }
};

class VectorEnv {
 public:
  VectorEnv(const std::string& settings_json, int num_envs, int threads, std::uint64_t seed)
      : settings_(settings_from_json(settings_json)), seed_(seed) {
    if (num_envs < 1) throw py::value_error("num_envs must be at least 1");
    py::gil_scoped_release release;
    venv_ = std::make_unique<env::VectorEnv>(problem::build_instance(settings_), num_envs, threads,
                                             env::Autoreset::kNextStep);
  }

  int num_envs() const { return venv_->num_envs(); }
  int num_agents() const { return venv_->num_agents(); }

  // seed given: env k restarts its stream at seed + k. None: the constructor's seed the first
  // time, afterwards each env continues its own stream.
  py::tuple reset(std::optional<std::uint64_t> seed) {
    if (!seed && !reset_once_) seed = seed_;
    StepOutput out(num_envs(), num_agents());
    {
      py::gil_scoped_release release;
      venv_->reset(seed, out.obs.mutable_data(), recorder(out));
    }
    reset_once_ = true;
    return py::make_tuple(out.obs, out.info());
  }

  py::tuple step(const py::handle& actions) {
    if (!reset_once_) throw Error("step() before reset(): call reset() first");
    const py::ssize_t n = num_agents();
    Doubles a = checked_doubles(actions, "actions", {num_envs(), n, 2}, false);
    const std::string bad = env::non_finite_action(*venv_, a.data());
    if (!bad.empty()) throw py::value_error("actions hold a non-finite value: " + bad);
    return advance([&](int k, env::PvEnv& e) { e.begin_step(a.data() + k * 2 * n); });
  }

  // Direct setpoints (kW, kvar injected; each (num_envs, n)), as the baselines act: the same
  // projection onto the inverter limits, delay, reward and autoreset as step().
  py::tuple step_setpoints(const py::handle& p_kw, const py::handle& q_kvar) {
    if (!reset_once_) throw Error("step_setpoints() before reset(): call reset() first");
    const py::ssize_t n = num_agents();
    Doubles p = checked_doubles(p_kw, "p_kw", {num_envs(), n});
    Doubles q = checked_doubles(q_kvar, "q_kvar", {num_envs(), n});
    return advance(
        [&](int k, env::PvEnv& e) { e.begin_step_setpoints(p.data() + k * n, q.data() + k * n); });
  }

  // The setpoints a baseline (control/baselines.h) chooses from each environment's present
  // state: (p_kw, q_kvar), each (num_envs, n). The baselines keep no state between steps, so
  // one built per call is the same controller evaluate() runs.
  py::tuple baseline_setpoints(const std::string& name, const std::string& priority) {
    control::BaselineOptions bo;
    bo.priority = control::parse_priority(priority);
    if (name == "voltvar-stable") {
      throw Error(
          "voltvar-stable designs its gains on the feeder before its first episode; "
          "run it with gridrl.evaluate(settings, \"voltvar-stable\")");
    }
    std::unique_ptr<control::Controller> c = control::make_baseline(name, bo);
    const py::ssize_t n = num_agents();
    Doubles p({py::ssize_t{num_envs()}, n}), q({py::ssize_t{num_envs()}, n});
    {
      py::gil_scoped_release release;
      for (int k = 0; k < num_envs(); ++k) {
        c->act(venv_->env(k), p.mutable_data() + k * n, q.mutable_data() + k * n);
      }
    }
    return py::make_tuple(p, q);
  }

  std::vector<std::string> agent_names() const {
    std::vector<std::string> names;
    for (const env::Agent& ag : first().agents()) names.push_back(ag.load_name);
    return names;
  }

  Doubles s_kva() const {
    Doubles out(num_agents());
    for (int i = 0; i < num_agents(); ++i) out.mutable_data()[i] = first().s_kva(i);
    return out;
  }

  Doubles p_rated_kw() const {
    Doubles out(num_agents());
    for (int i = 0; i < num_agents(); ++i) out.mutable_data()[i] = first().p_rated_kw(i);
    return out;
  }

  std::string settings_json() const { return problem::to_json(settings_).dump(); }

 private:
  const env::PvEnv& first() const { return venv_->env(0); }

  // Steps the environments, each begun by begin_env(k, env), without the GIL and returns
  // step()'s tuple.
  py::tuple advance(const env::VectorEnv::BeginFn& begin_env) {
    StepOutput out(num_envs(), num_agents());
    {
      py::gil_scoped_release release;
      venv_->advance(begin_env, recorder(out), out.obs.mutable_data());
    }
    return py::make_tuple(out.obs, out.reward, out.terminated, out.truncated, out.info());
  }

  // Writes env k's part of a step into row k of `out`; runs on a pool thread, so only raw
  // pointers into the preallocated arrays, no Python. A failed power flow is a terminal state
  // (its penalty is the last reward); the end of the episode's steps is a time limit.
  static env::VectorEnv::Record recorder(StepOutput& out) {
    return [&out](int k, const env::PvEnv& e, const env::EnvStep& s) {
      const int n = e.num_agents();
      out.reward.mutable_data()[k] = s.stepped ? s.result.reward : 0.0;
      out.terminated.mutable_data()[k] = s.terminated();
      out.truncated.mutable_data()[k] = s.truncated();
      out.failed.mutable_data()[k] = s.terminated();
      double* rewards = out.agent_rewards.mutable_data() + k * n;
      if (s.stepped) {
        std::copy(e.agent_rewards().begin(), e.agent_rewards().end(), rewards);
      } else {
        std::fill(rewards, rewards + n, 0.0);
      }
      for (int i = 0; i < n; ++i) {
        out.v_pu.mutable_data()[k * n + i] = e.v_pu(i);
        out.p_kw.mutable_data()[k * n + i] = e.p_kw(i);
        out.q_kvar.mutable_data()[k * n + i] = e.q_kvar(i);
        out.p_env_kw.mutable_data()[k * n + i] = e.p_env_kw(i);
        out.violation.mutable_data()[k * n + i] = e.violates(i);
      }
      out.hour.mutable_data()[k] = e.hour();
      out.stepped.mutable_data()[k] = s.stepped;
      out.present.mutable_data()[k] = true;
    };
  }

  problem::ProblemSettings settings_;
  std::uint64_t seed_;
  std::unique_ptr<env::VectorEnv> venv_;
  bool reset_once_ = false;
};

// One PvEnv stepped from C++ alone, timed: what `gridrl bench env` measures on one thread, in
// the same process as a Python loop, so that python/bench.py can alternate the two in short
// rounds (a busy machine then slows both alike) and the ratio is the boundary's cost.
class CppStepper {
 public:
  CppStepper(const std::string& settings_json, std::uint64_t seed) {
    const problem::ProblemSettings p = settings_from_json(settings_json);
    py::gil_scoped_release release;
    env_ = std::make_unique<env::PvEnv>(problem::build_instance(p));
    env_->reset(seed);
  }

  // Steps through actions (T, n, 2), resetting when an episode ends; returns the seconds.
  double run(const py::handle& actions_in) {
    const py::ssize_t n = env_->num_agents();
    py::array raw = py::array::ensure(actions_in);
    if (!raw || raw.ndim() != 3) throw py::value_error("actions must have shape (T, n, 2)");
    const py::ssize_t steps = raw.shape(0);
    Doubles a = checked_doubles(actions_in, "actions", {steps, n, 2});
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    for (py::ssize_t t = 0; t < steps; ++t) {
      if (env_->step(a.data() + t * 2 * n).done) env_->reset();
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

 private:
  std::unique_ptr<env::PvEnv> env_;
};

}  // namespace

void register_vector_env(py::module_& m) {
  py::class_<VectorEnv>(m, "VectorEnv",
                        "K PV-control environments (the low-level object behind "
                        "gridrl.VectorEnv; settings as a JSON object of problem fields)")
      .def(py::init<const std::string&, int, int, std::uint64_t>(), py::arg("settings_json"),
           py::arg("num_envs") = 1, py::arg("threads") = 1, py::arg("seed") = 1)
      .def("reset", &VectorEnv::reset, py::arg("seed") = py::none())
      .def("step", &VectorEnv::step, py::arg("actions"))
      .def("step_setpoints", &VectorEnv::step_setpoints, py::arg("p_kw"), py::arg("q_kvar"))
      .def("baseline_setpoints", &VectorEnv::baseline_setpoints, py::arg("name"),
           py::arg("priority") = "reactive")
      .def_property_readonly("num_envs", &VectorEnv::num_envs)
      .def_property_readonly("num_agents", &VectorEnv::num_agents)
      .def_property_readonly("agent_names", &VectorEnv::agent_names)
      .def_property_readonly("s_kva", &VectorEnv::s_kva)
      .def_property_readonly("p_rated_kw", &VectorEnv::p_rated_kw)
      .def_property_readonly("settings_json", &VectorEnv::settings_json);
  py::class_<CppStepper>(m, "_CppStepper")
      .def(py::init<const std::string&, std::uint64_t>(), py::arg("settings_json"),
           py::arg("seed") = 1)
      .def("run", &CppStepper::run, py::arg("actions"));
}

}  // namespace gridrl::python
