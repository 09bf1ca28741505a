#include "env/feeder_loads.h"

#include <cmath>
#include <string>

#include "common/error.h"

namespace gridrl::env {

double RowBlend::value(const std::vector<double>& series) const {
  const double a = series[static_cast<size_t>(row0)];
  return w == 0 ? a : a + w * (series[static_cast<size_t>(row1)] - a);
}

RowBlend row_blend(double hours, int rows, double minutes_per_row) {
  const double x = hours * 60.0 / minutes_per_row - 1.0;  // in rows, 0 at row 0's point
  double whole = std::floor(x);
  double w = x - whole;
  if (w > 1 - 1e-9) {
    whole += 1;
    w = 0;
  } else if (w < 1e-9) {
    w = 0;
  }
  const long long n = rows;
  long long r0 = static_cast<long long>(whole) % n;
  if (r0 < 0) r0 += n;
  RowBlend b;
  b.row0 = static_cast<int>(r0);
  b.row1 = static_cast<int>((r0 + 1) % n);
  b.w = w;
  return b;
}

int row_at(double hours, int rows, double minutes_per_row) {
  long long r = static_cast<long long>(std::floor(hours * 60.0 / minutes_per_row + 1e-9)) % rows;
  if (r < 0) r += rows;
  return static_cast<int>(r);
}

void FeederLoads::set_blend(powerflow::PowerFlow* pf, const RowBlend& blend, double scale) const {
  for (size_t k = 0; k < series.size(); ++k) {
    if (series[k] == nullptr || injection[k] < 0) continue;
    pf->set_injection_power(injection[k], scale * blend.value(series[k]->p_kw),
                            scale * blend.value(series[k]->q_kvar));
  }
}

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
