// Power flows solved in lockstep give each flow bitwise what its own solve() gives, whether
// its factors are shared with others or not, and those with the same factors do share passes.
#include "powerflow/lockstep_solver.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "feeders/builtin_feeder.h"
#include "model/circuit.h"
#include "session/session.h"

namespace gridrl::powerflow {
namespace {

using session::Session;

// The built-in feeder with every load scaled by its own factor (different per flow `f`), and
// for `tapped` flows the first transformer's second winding one tap step up (other factors).
std::unique_ptr<Session> make_flow(int f, bool tapped) {
  auto s = std::make_unique<Session>();
  s->run_text(feeders::make_builtin_feeder({}).dss_script, "built-in feeder", ".");
  PowerFlow& pf = s->powerflow();
  if (tapped) {
    s->circuit().transformers.items()[0].windings[1].tap += 0.00625;
    pf.refresh_primitive(model::ElementClass::kTransformer, 0);
  }
  for (size_t l = 0; l < s->circuit().loads.size(); ++l) {
    const int k = pf.load_injection(l);
    if (k < 0) continue;
    const double scale = 0.6 + 0.1 * f + 0.05 * static_cast<double>(l % 7);
    pf.set_injection_power(k, scale * pf.injection_p_kw(k), scale * pf.injection_q_kvar(k));
  }
  return s;
}

TEST(LockstepSolver, EachFlowIsBitwiseItsOwnSolveAndEqualFactorsSharePasses) {
  // Flows 0 and 2 have the same factors, 1 and 3 others (the same as each other's): two groups
  // of two, apart in the order.
  const std::vector<bool> tapped = {false, true, false, true};
  const int n = static_cast<int>(tapped.size());
  std::vector<std::unique_ptr<Session>> alone, together;
  for (int f = 0; f < n; ++f) {
    alone.push_back(make_flow(f, tapped[static_cast<size_t>(f)]));
    together.push_back(make_flow(f, tapped[static_cast<size_t>(f)]));
  }
  LockstepSolver solver;
  std::vector<PowerFlow*> flows;
  std::vector<const SolveOptions*> options;
  std::vector<SolveOptions> own_options;
  for (auto& s : together) own_options.push_back(s->options());
  for (int f = 0; f < n; ++f) {
    flows.push_back(&together[static_cast<size_t>(f)]->powerflow());
    options.push_back(&own_options[static_cast<size_t>(f)]);
  }
  std::vector<SolveSummary> summaries(static_cast<size_t>(n));
  for (int round = 0; round < 3; ++round) {  // warm starts from the last round's voltages
    solver.solve(n, flows.data(), options.data(), summaries.data());
    for (int f = 0; f < n; ++f) {
      const size_t i = static_cast<size_t>(f);
      const SolveSummary own = alone[i]->powerflow().solve(own_options[i]);
      ASSERT_TRUE(own.converged());
      EXPECT_EQ(summaries[i].status, own.status) << "flow " << f;
      EXPECT_EQ(summaries[i].iterations, own.iterations) << "flow " << f;
      EXPECT_EQ(summaries[i].max_change_pu, own.max_change_pu) << "flow " << f;
      // Exact on purpose: the same operations in the same order.
      EXPECT_TRUE(flows[i]->voltages() == alone[i]->powerflow().voltages()) << "flow " << f;
    }
    // Different loads: the flows of a group need different iteration counts, so groups shrink
    // as their members finish; the next round's loads move again.
    for (int f = 0; f < n; ++f) {
      for (auto* s :
           {alone[static_cast<size_t>(f)].get(), together[static_cast<size_t>(f)].get()}) {
        PowerFlow& pf = s->powerflow();
        const int k = pf.load_injection(static_cast<size_t>(f));
        pf.set_injection_power(k, 1.5 * pf.injection_p_kw(k), 1.5 * pf.injection_q_kvar(k));
      }
    }
  }
  EXPECT_GT(solver.sides_shared(), 0);
  // Flows 1 and 3 back to the untapped state: refactored, their factors are compared again and
  // all four flows form one group.
  for (int f : {1, 3}) {
    together[static_cast<size_t>(f)]->circuit().transformers.items()[0].windings[1].tap -= 0.00625;
    flows[static_cast<size_t>(f)]->refresh_primitive(model::ElementClass::kTransformer, 0);
  }
  const long long shared_before = solver.sides_shared();
  solver.solve(n, flows.data(), options.data(), summaries.data());
  EXPECT_GE(solver.sides_shared() - shared_before, 4);  // the first iteration: all four
  for (int f = 0; f < n; ++f) EXPECT_TRUE(summaries[static_cast<size_t>(f)].converged());
}

TEST(LockstepSolver, FlowsWithDifferentFactorsSolveAlone) {
  std::vector<std::unique_ptr<Session>> sessions;
  sessions.push_back(make_flow(0, false));
  sessions.push_back(make_flow(1, true));
  const SolveOptions options = sessions[0]->options();
  PowerFlow* flows[2] = {&sessions[0]->powerflow(), &sessions[1]->powerflow()};
  const SolveOptions* opts[2] = {&options, &options};
  SolveSummary summaries[2];
  LockstepSolver solver;
  solver.solve(2, flows, opts, summaries);
  EXPECT_TRUE(summaries[0].converged());
  EXPECT_TRUE(summaries[1].converged());
  EXPECT_GT(solver.sides_solved(), 0);
  EXPECT_EQ(solver.sides_shared(), 0);
}

}  // namespace
}  // namespace gridrl::powerflow
