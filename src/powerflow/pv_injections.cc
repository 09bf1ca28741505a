#include "powerflow/pv_injections.h"

#include <vector>

#include "model/pv_output.h"

namespace gridrl::powerflow {

void apply_pvsystems(PowerFlow* pf, model::SolveMode mode, double hour) {
  model::Circuit& c = pf->circuit();
  std::vector<model::PVSystem>& pvs = c.pvsystems.items();
  for (size_t i = 0; i < pvs.size(); ++i) {
    const int k = pf->pv_injection(i);
    if (k < 0) continue;
    model::PVSystem& pv = pvs[i];
    const model::PvOutput out =
        model::pv_solve_output(pv, c, model::pv_conditions(pv, c, mode, hour));
    pv.inverter_on = out.inverter_on;
    pv.kvar_out = out.q_kvar;
    pf->set_injection_power(k, -out.p_kw, -out.q_kvar);
  }
}

void apply_pv_snapshot(PowerFlow* pf) {
  model::Circuit& c = pf->circuit();
  for (const model::PVSystem& pv : c.pvsystems.items()) {
    if (pv.enabled) model::check_pv_inputs(pv, c, model::SolveMode::kSnapshot);
  }
  apply_pvsystems(pf, model::SolveMode::kSnapshot, 0);
}

}  // namespace gridrl::powerflow
