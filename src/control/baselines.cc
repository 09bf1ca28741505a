#include "control/baselines.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace gridrl::control {
namespace {

// Applies the inverter circle with the chosen priority (P is already <= p_env).
void limit(Priority priority, double s, double* p, double* q) {
  if ((*p) * (*p) + (*q) * (*q) <= s * s) return;
  if (priority == Priority::kReactive) {
    *q = std::clamp(*q, -s, s);
    *p = std::min(*p, std::sqrt(std::max(0.0, s * s - (*q) * (*q))));
  } else {
    const double q_max = std::sqrt(std::max(0.0, s * s - (*p) * (*p)));
    *q = std::clamp(*q, -q_max, q_max);
  }
}

class Mppt : public Controller {
 public:
  std::string name() const override { return "none"; }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override {
    for (int i = 0; i < env.num_agents(); ++i) {
      p_kw[i] = env.p_env_kw(i);
      q_kvar[i] = 0;
    }
  }
};

class Curves : public Controller {
 public:
  Curves(const BaselineOptions& o, bool vv, bool vw) : o_(o), vv_(vv), vw_(vw) {}
  std::string name() const override {
    return vv_ && vw_ ? "voltvar-voltwatt" : (vv_ ? "voltvar" : "voltwatt");
  }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override {
    for (int i = 0; i < env.num_agents(); ++i) {
      const double s = env.s_kva(i);
      const double v = env.v_pu(i);
      double p = env.p_env_kw(i);
      if (vw_) p = std::min(p, volt_watt_p_pu(o_.volt_watt, v) * env.p_rated_kw(i));
      double q = vv_ ? volt_var_q_pu(o_.volt_var, v) * s : 0.0;
      limit(o_.priority, s, &p, &q);
      p_kw[i] = p;
      q_kvar[i] = q;
    }
  }

 private:
  BaselineOptions o_;
  bool vv_, vw_;
};

class IntegralVoltVar : public Controller {
 public:
  explicit IntegralVoltVar(const BaselineOptions& o) : o_(o) {}
  std::string name() const override { return "voltvar-integral"; }
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override {
    const VoltVarCurve& c = o_.volt_var;
    const double q_floor = std::min(c.q4, 0.0), q_ceiling = std::max(c.q1, 0.0);
    for (int i = 0; i < env.num_agents(); ++i) {
      const double s = env.s_kva(i);
      const double v = env.v_pu(i);
      // Error toward the dead band: positive when V is low (inject), negative when high.
      const double error = v < c.v2 ? c.v2 - v : (v > c.v3 ? c.v3 - v : 0.0);
      const double step =
          std::clamp(o_.integral_gain * error, -o_.integral_max_step, o_.integral_max_step);
      double q = std::clamp(env.q_kvar(i) / s + step, q_floor, q_ceiling) * s;
      double p = env.p_env_kw(i);
      limit(o_.priority, s, &p, &q);
      p_kw[i] = p;
      q_kvar[i] = q;
    }
  }

 private:
  BaselineOptions o_;
};

}  // namespace

std::vector<std::string> baseline_names() {
  return {"none", "voltvar", "voltvar-integral", "voltwatt", "voltvar-voltwatt"};
}

std::unique_ptr<Controller> make_baseline(const std::string& name, const BaselineOptions& o) {
  if (!o.volt_var.IsValid()) throw Error("Volt-VAR curve needs v1 < v2 <= v3 < v4");
  if (!o.volt_watt.IsValid()) throw Error("Volt-Watt curve needs v1 < v2 and p2 <= p1");
  if (name == "none" || name == "mppt") return std::make_unique<Mppt>();
  if (name == "voltvar") return std::make_unique<Curves>(o, true, false);
  if (name == "voltwatt") return std::make_unique<Curves>(o, false, true);
  if (name == "voltvar-voltwatt") return std::make_unique<Curves>(o, true, true);
  if (name == "voltvar-integral") return std::make_unique<IntegralVoltVar>(o);
  std::string known;
  for (const std::string& n : baseline_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown controller '" + name + "' (known: " + known + ", policy:DIR)");
}

Priority parse_priority(const std::string& text) {
  if (text == "reactive" || text == "q") return Priority::kReactive;
  if (text == "active" || text == "p") return Priority::kActive;
  throw Error("unknown priority '" + text + "' (use reactive or active)");
}

}  // namespace gridrl::control
