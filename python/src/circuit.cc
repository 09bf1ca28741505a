// gridrl.Circuit: an OpenDSS script (or the built-in feeder) loaded into a session, solved on
// demand, its node voltages as NumPy arrays (one copy per call, never per element).
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <complex>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "common/error.h"
#include "common/strings.h"
#include "powerflow/controls.h"
#include "powerflow/time_modes.h"
#include "session/feeder.h"
#include "session/session.h"

namespace gridrl::python {
namespace {

struct SolveResult {
  bool converged = false;
  int iterations = 0;  // of the final power-flow solve
  int control_iterations = 0;
  int total_iterations = 0;
  bool controls_settled = true;
  double max_change_pu = 0;
  std::string report;
};

struct Regulator {
  std::string name;
  int tap = 0;          // steps from the centre of the range
  double tap_pu = 1.0;  // the regulated winding's tap
};

class Circuit {
 public:
  explicit Circuit(const session::FeederSpec& feeder) : feeder_(feeder) {
    py::gil_scoped_release release;
    session::load_feeder(&session_, feeder);
  }

  // As `gridrl solve` does: with a tolerance, re-solve to it with up to 500 iterations (how
  // OpenDSS reference answers are computed); otherwise solve only when the script never did or
  // a load changed since, so that an untouched script gives exactly the CLI's numbers.
  SolveResult solve(std::optional<double> tolerance) {
    {
      py::gil_scoped_release release;
      if (tolerance) {
        session_.circuit().settings.tolerance = *tolerance;
        session_.circuit().settings.max_iterations = 500;
        session_.solve();
      } else if (dirty_ && session_.solved()) {
        session_.solve();
      }
      session_.ensure_solved();
    }
    dirty_ = false;
    return summary();
  }

  std::vector<std::string> node_names() {
    const powerflow::Network& net = session_.powerflow().network();
    std::vector<std::string> names(static_cast<size_t>(net.num_nodes()));
    for (int i = 0; i < net.num_nodes(); ++i) names[static_cast<size_t>(i)] = net.node_name(i);
    return names;
  }

  py::array_t<std::complex<double>> voltages() {
    const std::vector<std::complex<double>>& v = solved_powerflow().voltages();
    py::array_t<std::complex<double>> out(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), out.mutable_data());
    return out;
  }

  py::array_t<double> voltages_pu() {
    powerflow::PowerFlow& pf = solved_powerflow();
    const int n = pf.network().num_nodes();
    py::array_t<double> out(n);
    double* d = out.mutable_data();
    for (int i = 0; i < n; ++i) d[i] = pf.vmag_pu(i);
    return out;
  }

  std::vector<std::string> loads() {
    std::vector<std::string> names;
    for (const model::Load& l : session_.circuit().loads.items()) names.push_back(l.name);
    return names;
  }

  void set_load(const std::string& name, std::optional<double> kw, std::optional<double> kvar) {
    const std::string key = to_lower(name);
    if (session_.circuit().loads.find(key) == nullptr) {
      throw Error("no load named '" + name + "' in " + session::feeder_origin(feeder_));
    }
    const size_t index = session_.circuit().loads.position(key);
    double cur_kw = 0, cur_kvar = 0;
    current_kw_kvar(index, &cur_kw, &cur_kvar);
    set_one(index, kw ? check_finite(*kw, "kw") : cur_kw,
            kvar ? check_finite(*kvar, "kvar") : cur_kvar);
  }

  // Every load at once, in the order of .loads (kvar None: each keeps its kvar).
  void set_loads(const py::handle& kw, const py::handle& kvar) {
    const py::ssize_t n = static_cast<py::ssize_t>(session_.circuit().loads.size());
    auto p = checked_doubles(kw, "kw", {n});
    std::optional<py::array_t<double, py::array::c_style>> q;
    if (!kvar.is_none()) q = checked_doubles(kvar, "kvar", {n});
    for (size_t k = 0; k < static_cast<size_t>(n); ++k) {
      double cur_kw = 0, cur_kvar = 0;
      current_kw_kvar(k, &cur_kw, &cur_kvar);
      set_one(k, p.data()[k], q ? q->data()[k] : cur_kvar);
    }
  }

  // The loads' present kW and kvar, in the order of .loads.
  py::tuple load_powers() {
    const py::ssize_t n = static_cast<py::ssize_t>(session_.circuit().loads.size());
    py::array_t<double> kw(n), kvar(n);
    for (py::ssize_t k = 0; k < n; ++k) {
      current_kw_kvar(static_cast<size_t>(k), kw.mutable_data() + k, kvar.mutable_data() + k);
    }
    return py::make_tuple(kw, kvar);
  }

  // One OpenDSS command, as `gridrl solve -c` runs it (after the script, before the solve).
  void command(const std::string& text) {
    py::gil_scoped_release release;
    session_.interpreter().run_command(text, SourceLocation{"command", 0});
  }

  std::complex<double> source_power_kva() { return solved_powerflow().source_power_kva(); }

  std::complex<double> load_power_kva() {
    powerflow::PowerFlow& pf = solved_powerflow();
    std::complex<double> total(0, 0);
    for (int k = 0; k < pf.num_injections(); ++k) total += pf.injection_power_kva(k);
    return total;
  }

  std::vector<Regulator> regulators() {
    std::vector<Regulator> out;
    model::Circuit& c = session_.circuit();
    for (const model::RegControl& rc : c.regcontrols.items()) {
      const model::Transformer* t = c.transformers.find(rc.transformer);
      if (t == nullptr || !rc.enabled) continue;
      const int w = powerflow::regulated_winding(rc);
      out.push_back(
          {rc.name, powerflow::tap_position(*t, w), t->windings[static_cast<size_t>(w)].tap});
    }
    return out;
  }

  // One Solve in the circuit's time mode (Set Mode=Daily|Yearly|Duty): every step's clock,
  // node voltages (pu), regulated taps and capacitor steps in service, as NumPy arrays.
  py::dict solve_series() {
    const model::Circuit& c = session_.circuit();
    if (c.settings.mode == model::SolveMode::kSnapshot) {
      throw Error(
          "solve_series: the circuit is in snapshot mode; set a time mode first, e.g. "
          "command(\"Set mode=daily stepsize=1h number=24\")");
    }
    std::vector<int> hours;
    std::vector<double> secs, volts;
    std::vector<int> taps, caps;
    int nodes = 0;
    {
      py::gil_scoped_release release;
      session_.on_step = [&](const powerflow::TimeStep& step, powerflow::PowerFlow& pf) {
        hours.push_back(step.time.hour);
        secs.push_back(step.time.sec);
        nodes = pf.network().num_nodes();
        for (int n = 0; n < nodes; ++n) volts.push_back(pf.vmag_pu(n));
        for (const model::RegControl& rc : pf.circuit().regcontrols.items()) {
          const model::Transformer* t = pf.circuit().transformers.find(rc.transformer);
          const int w = powerflow::regulated_winding(rc);
          taps.push_back(t == nullptr ? 0 : powerflow::tap_position(*t, w));
        }
        for (const model::Capacitor& cap : pf.circuit().capacitors.items()) {
          caps.push_back(powerflow::capacitor_steps_in(cap));
        }
      };
      try {
        session_.interpreter().run_command("Solve", SourceLocation{"solve_series", 0});
      } catch (...) {
        session_.on_step = nullptr;
        throw;
      }
      session_.on_step = nullptr;
    }
    dirty_ = false;
    const py::ssize_t steps = static_cast<py::ssize_t>(hours.size());
    auto matrix = [steps](const auto& values, py::ssize_t cols) {
      using T = typename std::decay_t<decltype(values)>::value_type;
      py::array_t<T> a({steps, cols});
      std::copy(values.begin(), values.end(), a.mutable_data());
      return a;
    };
    py::dict d;
    d["hour"] = py::array_t<int>(steps, hours.data());
    d["sec"] = py::array_t<double>(steps, secs.data());
    d["voltages_pu"] = matrix(volts, nodes);
    const powerflow::TimeSeriesSummary& ts = session_.last_series();
    d["taps"] = matrix(taps, steps == 0 ? 0 : static_cast<py::ssize_t>(taps.size()) / steps);
    d["capacitor_steps"] =
        matrix(caps, steps == 0 ? 0 : static_cast<py::ssize_t>(caps.size()) / steps);
    std::vector<std::string> regs, banks;
    for (const model::RegControl& rc : c.regcontrols.items()) regs.push_back(rc.name);
    for (const model::Capacitor& cap : c.capacitors.items()) banks.push_back(cap.name);
    d["regcontrols"] = regs;
    d["capacitors"] = banks;
    d["tap_operations"] = ts.tap_operations;
    d["capacitor_switchings"] = ts.capacitor_switchings;
    return d;
  }

  std::string name() { return session_.circuit().name; }
  std::string origin() const { return session::feeder_origin(feeder_); }

 private:
  static double check_finite(double x, const char* what) {
    if (!std::isfinite(x)) throw py::value_error(std::string(what) + " must be finite");
    return x;
  }

  // The load's present powers: the power flow's injection when it has one (what set_load
  // changed), else the script's kW/kvar.
  void current_kw_kvar(size_t index, double* kw, double* kvar) {
    const int inj = session_.powerflow().load_injection(index);
    if (inj >= 0) {
      *kw = session_.powerflow().injection_p_kw(inj);
      *kvar = session_.powerflow().injection_q_kvar(inj);
      return;
    }
    model::load_kw_kvar(session_.circuit().loads.items()[index], kw, kvar);
  }

  // Into both the power flow (the next solve sees it without a rebuild) and the circuit (a
  // rebuild after a topology change keeps it).
  void set_one(size_t index, double kw, double kvar) {
    model::Load& l = session_.circuit().loads.items()[index];
    l.kw = kw;
    l.kvar = kvar;
    l.spec = model::Load::Spec::kKwKvar;
    model::end_load_edit(l);  // as an OpenDSS `kW= kvar=` edit ends: pf and kVA follow
    const int inj = session_.powerflow().load_injection(index);
    if (inj >= 0) session_.powerflow().set_injection_power(inj, kw, kvar);
    dirty_ = true;
  }

  powerflow::PowerFlow& solved_powerflow() {
    if (!session_.solved()) throw Error(origin() + " is not solved yet: call solve() first");
    return session_.powerflow();
  }

  SolveResult summary() const {
    const powerflow::ControlSummary& c = session_.last();
    return {c.last.converged(), c.last.iterations,    c.control_iterations, c.total_iterations,
            c.controls_settled, c.last.max_change_pu, c.last.report()};
  }

  session::FeederSpec feeder_;
  session::Session session_;
  bool dirty_ = false;  // a load changed since the last solve
};

}  // namespace

void register_circuit(py::module_& m) {
  py::class_<SolveResult>(m, "SolveResult", "The summary of a solve (controls included)")
      .def_readonly("converged", &SolveResult::converged)
      .def_readonly("iterations", &SolveResult::iterations,
                    "power-flow iterations of the final solve")
      .def_readonly("control_iterations", &SolveResult::control_iterations)
      .def_readonly("total_iterations", &SolveResult::total_iterations)
      .def_readonly("controls_settled", &SolveResult::controls_settled)
      .def_readonly("max_change_pu", &SolveResult::max_change_pu)
      .def_readonly("report", &SolveResult::report)
      .def("__repr__", [](const SolveResult& s) { return "<SolveResult " + s.report + ">"; });
  py::class_<Regulator>(m, "Regulator")
      .def_readonly("name", &Regulator::name)
      .def_readonly("tap", &Regulator::tap)
      .def_readonly("tap_pu", &Regulator::tap_pu)
      .def("__repr__", [](const Regulator& r) {
        return "<Regulator " + r.name + " tap " + std::to_string(r.tap) + ">";
      });
  py::class_<Circuit>(m, "Circuit", "An OpenDSS circuit with gridrl's power flow attached")
      .def_static(
          "from_dss",
          [](const std::string& path) {
            return std::make_unique<Circuit>(session::FeederSpec{path, 1});
          },
          py::arg("path"), "Runs an OpenDSS script (solving where it says Solve)")
      .def_static(
          "builtin",
          [](std::uint64_t seed) {
            return std::make_unique<Circuit>(session::FeederSpec{"", seed});
          },
          py::arg("seed") = 1, "The built-in synthetic feeder of a seed")
      .def("solve", &Circuit::solve, py::arg("tolerance") = py::none())
      .def_property_readonly("name", &Circuit::name)
      .def_property_readonly("node_names", &Circuit::node_names)
      .def_property_readonly("voltages", &Circuit::voltages, "node voltages, complex volts")
      .def_property_readonly("voltages_pu", &Circuit::voltages_pu,
                             "node voltage magnitudes on the bus's line-to-neutral base")
      .def_property_readonly("loads", &Circuit::loads)
      .def("set_load", &Circuit::set_load, py::arg("name"), py::kw_only(),
           py::arg("kw") = py::none(), py::arg("kvar") = py::none())
      .def("set_loads", &Circuit::set_loads, py::arg("kw"), py::arg("kvar") = py::none())
      .def("command", &Circuit::command, py::arg("text"),
           "Runs one OpenDSS command, as gridrl solve -c does (e.g. \"Transformer.reg1.taps=[1 "
           "1.05]\")")
      .def_property_readonly("load_powers", &Circuit::load_powers,
                             "(kw, kvar) arrays of the loads' present powers, in .loads order")
      .def_property_readonly("source_power_kva", &Circuit::source_power_kva)
      .def_property_readonly("load_power_kva", &Circuit::load_power_kva)
      .def_property_readonly("regulators", &Circuit::regulators)
      .def("solve_series", &Circuit::solve_series,
           "One Solve in the circuit's time mode (after command(\"Set mode=daily ...\")): a dict "
           "of NumPy arrays, one row per step: hour, sec, voltages_pu (steps x nodes, in "
           "node_names order), taps (steps x RegControls), capacitor_steps (steps x capacitors); "
           "and regcontrols, capacitors (names), tap_operations (per RegControl), "
           "capacitor_switchings (per Capacitor)")
      .def("__repr__", [](Circuit& c) { return "<gridrl.Circuit " + c.origin() + ">"; });
}

}  // namespace gridrl::python
