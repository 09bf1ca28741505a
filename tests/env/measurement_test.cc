// The environment's physics against references that share none of its code: the voltage each
// agent measures and the power each inverter injects (bus, phases, sign), on a two-bus circuit
// against the closed-form solution of a stiff source feeding a constant-PQ load through a line,
// and on a circuit with every kind of agent (three-phase, one phase of three, single-phase delta
// measured line to line, 240 V loads on a split-phase 120/240 V secondary, wye and delta) against
// the engine's plain solve of the same script with each inverter written as an OpenDSS load of
// negative power, the measures formed here from the node voltages by name.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "builtin_data.h"
#include "data/load_data.h"
#include "dss/script_dir.h"
#include "env/pv_env.h"
#include "session/session.h"

namespace gridrl::env {
namespace {

using cplx = std::complex<double>;

EnvConfig exact_config() {
  EnvConfig c;
  c.pv_scale = 3;
  c.tolerance_pu = 1e-11;  // the references are exact: solve the environment as tightly
  c.max_iterations = 200;
  c.settle_regulators = false;
  return c;
}

// Holds the setpoints (kW, kvar injected per agent) until the environment's state has them.
void hold_setpoints(PvEnv* env, const std::vector<double>& p_kw,
                    const std::vector<double>& q_kvar) {
  for (int k = 0; k < 20; ++k) {
    const StepResult r = env->step_setpoints(p_kw.data(), q_kvar.data());
    ASSERT_FALSE(r.powerflow_failed);
  }
  for (int i = 0; i < env->num_agents(); ++i) {
    ASSERT_NEAR(env->p_kw(i), p_kw[static_cast<size_t>(i)], 1e-9) << "agent " << i;
    ASSERT_NEAR(env->q_kvar(i), q_kvar[static_cast<size_t>(i)], 1e-9) << "agent " << i;
  }
}

// One phase of a balanced three-phase feed: source Vs (volts, line to neutral) through Z = R + jX
// (ohm) into a load drawing S = P + jQ (W, var) per phase. |V|^2 solves
// |V|^4 - (Vs^2 - 2(RP + XQ)) |V|^2 + |Z|^2 |S|^2 = 0 (the larger root).
double closed_form_v(double vs, double r, double x, double p_w, double q_var) {
  const double a = vs * vs - 2 * (r * p_w + x * q_var);
  const double z2s2 = (r * r + x * x) * (p_w * p_w + q_var * q_var);
  return std::sqrt((a + std::sqrt(a * a - 4 * z2s2)) / 2);
}

TEST(EnvPhysics, TwoBusVoltageIsTheClosedFormWithTheInverterInjecting) {
  // Z0 = Z1 and no shunt capacitance: three uncoupled single-phase circuits.
  testing::ScriptDir d;
  const double r = 0.8, x = 1.2, kv = 12.47;
  const std::string script = d.write(
      "two_bus.dss",
      "Clear\nNew Circuit.two basekV=12.47 pu=1.0 phases=3 bus1=src MVAsc3=1e10 MVAsc1=1e10\n"
      "New Line.l bus1=src bus2=b phases=3 R1=0.8 X1=1.2 R0=0.8 X0=1.2 C1=0 C0=0 length=1 "
      "units=none\n"
      "New Load.ld bus1=b phases=3 kV=12.47 kW=900 kvar=300 model=1 vminpu=0.5 vmaxpu=1.5\n"
      "Set VoltageBases=[12.47]\nCalcVoltageBases\n");
  PvEnv env(FeederSpec{script}, testing::constant_load_data({{"ld", 900, 300}}), exact_config());
  ASSERT_EQ(env.num_agents(), 1);
  EXPECT_EQ(env.agents()[0].measure, VoltageMeasure::kPositiveSequence);
  std::uint64_t seed = 1;  // a sunny episode (p_env ~ U[0, k x])
  env.reset(seed);
  while (env.p_env_kw(0) < 0.5 * env.p_rated_kw(0)) env.reset(++seed);
  const double vs = kv * 1e3 / std::sqrt(3.0);
  // Absorbing at night, half the sun at unity power factor, all of it with Q injected: the
  // voltage follows the injection only if the inverter injects (a sign flip moves it the other
  // way). Setpoints as fractions of the sun p_env and of the rating S, inside the limits.
  const double p_env = env.p_env_kw(0), s = env.s_kva(0);
  const std::vector<std::vector<double>> setpoints = {
      {0, -0.2 * s}, {0.5 * p_env, 0}, {p_env, 0.3 * s}};
  for (const std::vector<double>& pq : setpoints) {
    hold_setpoints(&env, {pq[0]}, {pq[1]});
    const double p_w = (900 - pq[0]) * 1e3 / 3, q_var = (300 - pq[1]) * 1e3 / 3;
    const double expected = closed_form_v(vs, r, x, p_w, q_var) / vs;
    EXPECT_NEAR(env.v_pu(0), expected, 1e-8) << "P " << pq[0] << " kW, Q " << pq[1] << " kvar";
  }
}

// A feeder with one agent of each measure. The transformer's secondary is a 120/240 V
// split-phase service; the delta load is single-phase across two phases of the 12.47 kV system.
const char* kMixedFeeder =
    "Clear\nNew Circuit.mixed basekV=12.47 pu=1.02 phases=3 bus1=src MVAsc3=2000 MVAsc1=1800\n"
    "New Line.trunk bus1=src bus2=b phases=3 R1=0.9 X1=1.6 R0=2.1 X0=4.4 C1=0 C0=0 length=1 "
    "units=none\n"
    "New Line.lateral bus1=b bus2=c phases=3 R1=1.4 X1=1.1 R0=3.0 X0=2.9 C1=0 C0=0 length=1 "
    "units=none\n"
    "New Transformer.ct phases=1 windings=3 buses=[c.2 s.1.0 s.0.2] kvs=[7.2 0.12 0.12] "
    "kvas=[50 50 50] %rs=[0.6 1.2 1.2] xhl=2.04 xht=2.04 xlt=1.36 %imag=0 %noloadloss=0\n"
    "New Load.three bus1=b phases=3 kV=12.47 kW=600 kvar=200 model=1 vminpu=0.5 vmaxpu=1.5\n"
    "New Load.one bus1=c.3 phases=1 kV=7.2 kW=150 kvar=50 model=1 vminpu=0.5 vmaxpu=1.5\n"
    "New Load.delta bus1=c.1.2 phases=1 conn=delta kV=12.47 kW=250 kvar=80 model=1 "
    "vminpu=0.5 vmaxpu=1.5\n"
    "New Load.house bus1=s.1.2 phases=1 kV=0.24 kW=12 kvar=4 model=1 vminpu=0.5 vmaxpu=1.5\n"
    "New Load.house2 bus1=s.1.2 phases=1 conn=delta kV=0.24 kW=7 kvar=2 model=1 vminpu=0.5 "
    "vmaxpu=1.5\n"
    "Set VoltageBases=[12.47 0.208]\nCalcVoltageBases\n";

// The inverters as OpenDSS loads of negative power at their loads' connections.
const char* kInvertersAsLoads[] = {
    "New Load.pv_three bus1=b phases=3 kV=12.47",
    "New Load.pv_one bus1=c.3 phases=1 kV=7.2",
    "New Load.pv_delta bus1=c.1.2 phases=1 conn=delta kV=12.47",
    "New Load.pv_house bus1=s.1.2 phases=1 kV=0.24",
    "New Load.pv_house2 bus1=s.1.2 phases=1 conn=delta kV=0.24",
};

cplx node_v(const powerflow::PowerFlow& pf, const std::string& bus, int number) {
  const powerflow::Network& net = pf.network();
  for (int k = 0; k < net.num_nodes(); ++k) {
    if (net.node_name(k) == bus + "." + std::to_string(number)) return pf.voltages()[k];
  }
  ADD_FAILURE() << "no node " << bus << "." << number;
  return 0;
}

double kv_base_ln(const powerflow::PowerFlow& pf, const std::string& bus) {
  const int b = pf.network().find_bus(bus);
  return b >= 0 ? pf.network().buses()[static_cast<size_t>(b)].kv_base_ln : 0.0;
}

TEST(EnvPhysics, EveryMeasureAndInjectionAgreesWithThePlainSolveOfTheSameScript) {
  testing::ScriptDir d;
  const std::string script = d.write("mixed.dss", kMixedFeeder);
  PvEnv env(FeederSpec{script},
            testing::constant_load_data({{"three", 600, 200},
                                         {"one", 150, 50},
                                         {"delta", 250, 80},
                                         {"house", 12, 4},
                                         {"house2", 7, 2}}),
            exact_config());
  ASSERT_EQ(env.num_agents(), 5);
  EXPECT_EQ(env.agents()[0].measure, VoltageMeasure::kPositiveSequence);
  EXPECT_EQ(env.agents()[1].measure, VoltageMeasure::kMeanPhase);
  EXPECT_EQ(env.agents()[2].measure, VoltageMeasure::kLineToLine);
  EXPECT_EQ(env.agents()[3].measure, VoltageMeasure::kMeanPhase);  // wye across the two legs
  EXPECT_EQ(env.agents()[4].measure, VoltageMeasure::kMeanPhase);  // delta across them
  env.reset(3);
  // Unequal injections, some absorbing, so that a misplaced or reversed one shows.
  const double p_share[] = {0.9, 0.4, 0.7, 0.6, 0.3}, q_share[] = {0.25, -0.3, 0.2, -0.15, 0.35};
  std::vector<double> p(5), q(5);
  for (int i = 0; i < 5; ++i) {
    p[static_cast<size_t>(i)] = p_share[i] * env.p_env_kw(i);
    q[static_cast<size_t>(i)] = q_share[i] * env.s_kva(i);
  }
  hold_setpoints(&env, p, q);

  std::string text = kMixedFeeder;
  for (size_t i = 0; i < p.size(); ++i) {
    text += std::string(kInvertersAsLoads[i]) + " kW=" + std::to_string(-p[i]) +
            " kvar=" + std::to_string(-q[i]) + " model=1 vminpu=0.01 vmaxpu=100\n";
  }
  text += "Set tolerance=1e-12 maxiterations=200\nSolve\n";
  session::Session session;
  session.run_text(text, "mixed with inverters as loads", d.str());
  const powerflow::PowerFlow& pf = session.powerflow();

  const cplx a = std::polar(1.0, 2 * M_PI / 3);
  const double base_b = kv_base_ln(pf, "b") * 1e3, base_c = kv_base_ln(pf, "c") * 1e3;
  const double base_s = kv_base_ln(pf, "s") * 1e3;
  ASSERT_GT(base_b, 0);
  ASSERT_GT(base_s, 0);
  const double v_three =
      std::abs(node_v(pf, "b", 1) + a * node_v(pf, "b", 2) + a * a * node_v(pf, "b", 3)) / 3 /
      base_b;
  const double v_one = std::abs(node_v(pf, "c", 3)) / base_c;
  const double v_delta =
      std::abs(node_v(pf, "c", 1) - node_v(pf, "c", 2)) / (base_c * std::sqrt(3.0));
  const double v_house = (std::abs(node_v(pf, "s", 1)) + std::abs(node_v(pf, "s", 2))) / 2 / base_s;
  const double expected[] = {v_three, v_one, v_delta, v_house, v_house};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(env.v_pu(i), expected[i], 1e-9) << "agent " << env.agents()[i].load_name;
  }
  // The line-to-line measure is not the mean of the two phases' line-to-neutral voltages here
  // (the lateral is unbalanced), so measuring one as the other cannot pass.
  const double mean_ln = (std::abs(node_v(pf, "c", 1)) + std::abs(node_v(pf, "c", 2))) / 2 / base_c;
  EXPECT_GT(std::fabs(mean_ln - v_delta), 1e-4);
}

}  // namespace
}  // namespace gridrl::env
