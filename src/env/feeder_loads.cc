#include "env/feeder_loads.h"

#include <string>

#include "common/error.h"

namespace gridrl::env {

void FeederLoads::set_row(powerflow::PowerFlow* pf, int row) const {
  const size_t r = static_cast<size_t>(row);
  for (size_t k = 0; k < series.size(); ++k) {
    if (series[k] == nullptr || injection[k] < 0) continue;
    pf->set_injection_power(injection[k], series[k]->p_kw[r], series[k]->q_kvar[r]);
  }
}

FeederLoads bind_feeder_loads(const model::Circuit& circuit, const powerflow::PowerFlow& pf,
                              const data::LoadData& data) {
  FeederLoads out;
  out.series.assign(circuit.loads.size(), nullptr);
  out.injection.assign(circuit.loads.size(), -1);
  std::vector<std::string> missing;
  for (size_t k = 0; k < circuit.loads.size(); ++k) {
    const model::Load& l = circuit.loads.items()[k];
    if (!l.enabled) continue;
    out.series[k] = data.find(l.name);
    out.injection[k] = pf.load_injection(k);
    if (out.series[k] == nullptr) missing.push_back(l.name);
  }
  if (!missing.empty()) {
    throw Error("load data " + data.source + " has no series for " +
                std::to_string(missing.size()) + " of the feeder's loads, e.g. Load." + missing[0]);
  }
  return out;
}

}  // namespace gridrl::env
