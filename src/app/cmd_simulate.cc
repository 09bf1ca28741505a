// gridrl simulate: a controller over days (or the year) of the load data, the loads and the
// sun moving, regulators and capacitors acting in time (control/simulation.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli_support.h"
#include "app/commands.h"
#include "app/controllers.h"
#include "app/interrupt.h"
#include "app/problem_options.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "common/strings.h"
#include "control/simulation.h"
#include "problem/simulation_json.h"

namespace gridrl::app {
namespace {

struct SimulateOptions {
  problem::ProblemSettings problem;
  std::string controller = "none";
  std::string priority = "reactive";
  std::string start = "1";
  double days = 1;
  bool year = false;
  std::string step = "1h";
  int control_steps = 0;
  std::string regulators = "time";
  std::string initial_controls = "settled";
  double cloud_minutes = 15;
  std::uint64_t seed = 1;
  double noise_pu = 0, load_scale = 1, outage_fraction = 0, outage_hours = 2;
  std::string out;
  int record_every = 1;
  bool json = false;
};

// "1s", "10 s", "1min", "15m", "1h", "3600" (seconds): seconds. Throws Error.
double parse_duration_s(const std::string& text) {
  const std::string t = to_lower(trim(text));
  size_t end = 0;
  double value = 0;
  try {
    value = std::stod(t, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  const std::string unit = trim(t.substr(end));
  double scale = 0;
  if (end == 0) {
    scale = 0;
  } else if (unit.empty() || unit == "s" || unit == "sec") {
    scale = 1;
  } else if (unit == "m" || unit == "min") {
    scale = 60;
  } else if (unit == "h" || unit == "hr") {
    scale = 3600;
  }
  if (scale == 0 || !(value > 0) || !std::isfinite(value)) {
    throw Error("--step " + text + ": give a positive time step with s, min or h (1s, 10s, " +
                "1min, 1h)");
  }
  return value * scale;
}

// "DAY" or "DAY:HOUR" (day 1 is the data's first; hour 0-24 of that day): hours since the
// data's start. Throws Error.
double parse_start_hours(const std::string& text, double data_hours) {
  const std::string t = trim(text);
  const size_t colon = t.find(':');
  double day = 0, hour = 0;
  try {
    size_t used = 0;
    const std::string d = t.substr(0, colon);
    day = std::stod(d, &used);
    if (used != d.size()) throw std::invalid_argument(d);
    if (colon != std::string::npos) {
      const std::string h = t.substr(colon + 1);
      hour = std::stod(h, &used);
      if (used != h.size()) throw std::invalid_argument(h);
    }
  } catch (const std::exception&) {
    throw Error("--start " + text + ": give DAY or DAY:HOUR (day 1 is the data's first)");
  }
  if (day != std::floor(day) || day < 1 || !(hour >= 0 && hour < 24)) {
    throw Error("--start " + text + ": the day is a whole number from 1, the hour in [0, 24)");
  }
  const double hours = 24 * (day - 1) + hour;
  if (hours >= data_hours) {
    throw Error("--start " + text + ": the load data cover " + number_text(data_hours / 24) +
                " days");
  }
  return hours;
}

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// steps.csv (the feeder per step) and agents.csv (each agent's V, P, Q per step), written as
// the run goes and committed at its end.
class StepWriter {
 public:
  StepWriter(const std::string& dir, const env::PvEnv& env, const model::Circuit& circuit,
             int every)
      : steps_(dir + "/steps.csv"), agents_(dir + "/agents.csv"), every_(every) {
    std::string head =
        "step,time_h,day,hour_of_day,failed,cloud_factor,v_min_pu,v_p05_pu,v_mean_pu,v_p95_pu,"
        "v_max_pu,"
        "agents_outside_range_a,p_env_kw,p_kw,q_kvar,source_kw,losses_kw,reward";
    for (const model::RegControl& rc : circuit.regcontrols.items()) head += ",tap_" + rc.name;
    steps_.write(head + "\n");
    std::string a = "step,time_h";
    for (const env::Agent& ag : env.agents()) {
      a += ",v_" + ag.load_name + ",p_" + ag.load_name + ",q_" + ag.load_name;
    }
    agents_.write(a + "\n");
  }
  void add(const control::SimulationStep& s) {
    if ((s.index - 1) % every_ != 0) return;
    const env::PvEnv& env = *s.env;
    const int n = env.num_agents();
    double vsum = 0, pe = 0, p = 0, q = 0;
    int outside = 0;
    sorted_v_.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double v = env.v_pu(i);
      sorted_v_[static_cast<size_t>(i)] = v;
      vsum += v;
      outside += control::kAnsiRangeA.outside(v) ? 1 : 0;
      pe += env.p_env_kw(i);
      p += env.p_kw(i);
      q += env.q_kvar(i);
    }
    std::string line = std::to_string(s.index) + "," + fmt(s.hours) + "," +
                       std::to_string(static_cast<long long>(std::floor(s.hours / 24)) + 1) + "," +
                       fmt(std::fmod(s.hours, 24.0)) + "," + (s.failed ? "1" : "0") + "," +
                       fmt(s.cloud_factor);
    if (s.failed) {
      line += ",,,,,,,,,,,,";  // no state to report
    } else {
      std::sort(sorted_v_.begin(), sorted_v_.end());
      line += "," + fmt(sorted_v_.front()) + "," + fmt(quantile(sorted_v_, 0.05)) + "," +
              fmt(vsum / n) + "," + fmt(quantile(sorted_v_, 0.95)) + "," + fmt(sorted_v_.back()) +
              "," + std::to_string(outside) + "," + fmt(pe) + "," + fmt(p) + "," + fmt(q) + "," +
              fmt(s.source_kw) + "," + fmt(s.losses_kw) + "," + fmt(env.reward_now());
    }
    for (int tap : *s.taps) line += "," + std::to_string(tap);
    steps_.write(line + "\n");
    std::string a = std::to_string(s.index) + "," + fmt(s.hours);
    for (int i = 0; i < n; ++i) {
      if (s.failed) {
        a += ",,,";
      } else {
        a += "," + fmt(env.v_pu(i)) + "," + fmt(env.p_kw(i)) + "," + fmt(env.q_kvar(i));
      }
    }
    agents_.write(a + "\n");
  }
  void commit() {
    steps_.commit();
    agents_.commit();
  }

 private:
  // Linear between order statistics (numpy's default).
  static double quantile(const std::vector<double>& sorted, double q) {
    const double pos = q * static_cast<double>(sorted.size() - 1);
    const size_t lo = static_cast<size_t>(pos);
    const size_t hi = std::min(lo + 1, sorted.size() - 1);
    return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
  }

  AtomicFileWriter steps_, agents_;
  int every_;
  std::vector<double> sorted_v_;
};

void print_summary(const control::SimulationResult& r, const control::SimulationOptions& so) {
  const control::SeriesFigures& f = r.figures;
  std::printf(
      "controller               %s (%d agents; %lld steps of %s s, %d control steps each)\n",
      r.controller.c_str(), r.agents, f.steps + f.failed_steps, fmt(so.step_s).c_str(),
      r.control_steps);
  std::printf("period                   hours %.4g .. %.4g of the data (%.4g days)\n",
              so.start_hours, r.end_hours, f.hours / 24);
  std::printf("outside Range A          %.1f agent-minutes (0.95-1.05 pu)\n",
              f.agent_minutes_outside_a);
  std::printf("outside Range B          %.1f agent-minutes (0.917-1.058 pu)\n",
              f.agent_minutes_outside_b);
  std::printf("voltage range            %.4f .. %.4f pu\n", f.v_min_pu, f.v_max_pu);
  std::printf(
      "PV energy                %.1f kWh available, %.1f delivered, %.1f curtailed (%.2f%%)\n",
      f.pv_available_kwh, f.pv_delivered_kwh, f.pv_curtailed_kwh(), 100 * f.curtailment_fraction());
  std::printf("reactive energy          %.1f kvarh injected, %.1f absorbed\n", f.q_injected_kvarh,
              f.q_absorbed_kvarh);
  std::printf("feeder                   %.1f kWh from the source, %.1f kWh losses\n", f.source_kwh,
              f.losses_kwh);
  int taps = 0, caps = 0;
  for (int t : f.tap_operations) taps += t;
  for (int c : f.capacitor_switchings) caps += c;
  std::printf("regulators, capacitors   %d tap operations (%zu regulators), %d switchings\n", taps,
              r.regcontrols.size(), caps);
  std::printf("problem                  mean reward %.4f, violations %.2f%% of agent-steps\n",
              f.mean_reward, 100 * f.violation_fraction);
  std::printf("power-flow failures      %lld steps\n", f.failed_steps);
  std::printf("time                     %.2f s\n", r.wall_s);
}

}  // namespace

void register_simulate(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  auto* cmd = app.add_subcommand(
      "simulate",
      "Run a controller over days of the load data, as deployed: the loads follow the data, the\n"
      "PV the sun (clear sky x passing clouds), regulators and capacitors act in time as\n"
      "OpenDSS's ControlMode=Time runs them, and the inverters' setpoints carry from step to\n"
      "step. Reports what utilities measure: agent-minutes outside ANSI Range A and B, voltage\n"
      "range, PV energy available/delivered/curtailed, reactive energy, losses, tap operations\n"
      "and capacitor switchings, and the problem's reward and violations (docs/simulate.md).\n"
      "Controllers as gridrl evaluate's (none, the rules, policy:DIR, oracle).");
  add_problem_options(cmd, &o->problem);
  cmd->add_option("--controller", o->controller,
                  "none | voltvar | voltvar-integral | voltvar-stable | voltwatt | "
                  "voltvar-voltwatt | oracle | policy:DIR")
      ->capture_default_str();
  cmd->add_option("--priority", o->priority,
                  "Who yields at the inverter limit for the curves: reactive or active")
      ->check(CLI::IsMember({"reactive", "active"}))
      ->capture_default_str();
  cmd->add_option("--start", o->start,
                  "DAY or DAY:HOUR the run starts at (day 1 is the data's first, e.g. 172:6 is "
                  "06:00 on June 21st of a year's data)")
      ->capture_default_str();
  cmd->add_option("--days", o->days, "Days to simulate (fractions allowed: 0.5 is 12 hours)")
      ->capture_default_str()
      ->check(real_between(0, 1e6, "days to simulate"));
  cmd->add_flag("--year", o->year, "Simulate the whole load data from its first row (--start 1)");
  cmd->add_option("--step", o->step, "Time step: 1s, 10s, 1min, 15min, 1h, ...")
      ->capture_default_str();
  cmd->add_option("--control-steps", o->control_steps,
                  "Controller steps (of the problem, 10 ms each) at each time step, the "
                  "conditions held; 0: one per simulated second, at most --episode-steps")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--regulators", o->regulators,
                  "Regulators and capacitors: time (OpenDSS's ControlMode=Time, with their "
                  "delays), static (the static control loop at every step) or frozen")
      ->check(CLI::IsMember({"time", "static", "frozen"}))
      ->capture_default_str();
  cmd->add_option("--initial-controls", o->initial_controls,
                  "Where regulators and capacitors start: settled (where the pass through the "
                  "data left them at the start) or script (as the script leaves them)")
      ->check(CLI::IsMember({"settled", "script"}))
      ->capture_default_str();
  cmd->add_option("--clouds", o->cloud_minutes,
                  "Correlation time of the passing clouds, minutes (0: a clear sky); the cloud "
                  "factor is uniform on [cloud_min, 1] at any moment")
      ->capture_default_str()
      ->check(real_at_least(0, "the clouds' correlation time, minutes"));
  cmd->add_option("--seed", o->seed, "Seed of the sky, the measurement noise and the outages")
      ->capture_default_str();
  cmd->add_option("--measurement-noise", o->noise_pu,
                  "Gaussian noise (pu, its standard deviation) on each voltage a controller sees")
      ->capture_default_str()
      ->check(real_at_least(0, "the measurement noise, pu"));
  cmd->add_option("--load-scale", o->load_scale, "Every load times this (load growth)")
      ->capture_default_str()
      ->check(real_at_least(0, "the load scale"));
  cmd->add_option("--outage", o->outage_fraction,
                  "Share of the time each inverter is offline (P = Q = 0), in random periods")
      ->capture_default_str()
      ->check(real_between(-1e-300, 1, "the share of time an inverter is offline"));
  cmd->add_option("--outage-hours", o->outage_hours, "Mean length of an outage, hours")
      ->capture_default_str()
      ->check(real_between(0, 1e9, "the outages' mean length, hours"));
  cmd->add_option("--out", o->out,
                  "Directory for steps.csv (the feeder per step), agents.csv (each agent's V, P, "
                  "Q per step) and summary.json (created)");
  cmd->add_option("--record-every", o->record_every, "Write every Nth step to the CSVs")
      ->capture_default_str()
      ->check(whole_at_least(1, "steps between written rows"));
  cmd->add_flag("--json", o->json, "Last stdout line: one JSON object with the results");
  cmd->callback([cmd, o, exit_code] {
    std::unique_ptr<control::Controller> controller = make_controller(
        o->controller, control::parse_priority(o->priority), cmd, true, &o->problem);
    control::SimulationOptions so;
    so.step_s = parse_duration_s(o->step);
    so.hours = 24 * o->days;
    if (!o->year) (void)control::simulation_steps(so);  // a bad period fails before the set-up
    so.regulators = control::parse_regulator_mode(o->regulators);
    so.settled_start = o->initial_controls == "settled";
    so.cloud_tau_s = 60 * o->cloud_minutes;
    so.seed = o->seed;
    so.control_steps = o->control_steps;
    so.measurement_noise_pu = o->noise_pu;
    so.load_scale = o->load_scale;
    so.outage_fraction = o->outage_fraction;
    so.outage_hours = o->outage_hours;
    env::PvEnv env(problem::build_instance(o->problem));
    if (!controller) controller = make_oracle(&env);
    const double data_hours = env.data().rows * env.data().minutes_per_row / 60.0;
    so.start_hours = o->year ? 0.0 : parse_start_hours(o->start, data_hours);
    so.hours = o->year ? data_hours : 24 * o->days;
    if (so.start_hours + so.hours > data_hours + 1e-9) {
      log::warn("the period runs past the load data's end (" + number_text(data_hours / 24) +
                " days): the data wrap around to their start");
    }
    const long long steps = control::simulation_steps(so);
    log::info("simulating " + controller->name() + " on " + std::to_string(env.num_agents()) +
              " agents: " + std::to_string(steps) + " steps of " + number_text(so.step_s) + " s");
    say_on_interrupt(
        "gridrl simulate: interrupted; nothing was written (results are written "
        "at the end). Run again, or split a long period with --start and --days.");
    std::unique_ptr<StepWriter> writer;
    if (!o->out.empty()) {
      std::filesystem::create_directories(o->out);
      writer = std::make_unique<StepWriter>(o->out, env, env.session().circuit(), o->record_every);
    }
    so.progress = [](double fraction) {
      log::info("simulate: " + number_text(std::round(1000 * fraction) / 10) + "% done");
      return false;
    };
    const control::SimulationResult r =
        control::simulate(&env, controller.get(), so, [&](const control::SimulationStep& s) {
          if (writer) writer->add(s);
        });
    if (r.figures.failed_steps > 0) {
      log::warn(std::to_string(r.figures.failed_steps) +
                " steps' power flows failed (not counted in the figures)");
    }
    if (writer) {
      writer->commit();
      write_file_atomic(o->out + "/summary.json",
                        problem::simulation_json(r, o->problem, so).dump(2) + "\n");
    }
    print_summary(r, so);
    if (o->json) std::printf("%s\n", problem::simulation_json(r, o->problem, so).dump().c_str());
    *exit_code = 0;
  });
}

}  // namespace gridrl::app
