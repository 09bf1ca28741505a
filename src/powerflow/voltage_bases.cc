#include "powerflow/voltage_bases.h"

#include <cmath>
#include <vector>

#include "common/error.h"
#include "powerflow/network.h"
#include "powerflow/sparse_lu.h"

namespace gridrl::powerflow {

const double kDefaultVoltageBasesKv[7] = {0.208, 0.480, 12.47, 24.9, 34.5, 115, 230};

void calc_voltage_bases(model::Circuit* circuit) {
  std::vector<double> bases = circuit->voltage_bases_kv;
  if (bases.empty())
    bases.assign(std::begin(kDefaultVoltageBasesKv), std::end(kDefaultVoltageBasesKv));
  Network net(*circuit, /*series_only=*/true);
  std::vector<std::complex<double>> values;
  net.assemble(&values);
  // Floating parts of the series network (e.g. delta secondaries) get a tiny shunt.
  for (int c = 0; c < net.num_nodes(); ++c) {
    for (int k = net.col_ptr()[static_cast<size_t>(c)];
         k < net.col_ptr()[static_cast<size_t>(c + 1)]; ++k) {
      if (net.row_idx()[static_cast<size_t>(k)] == c)
        values[static_cast<size_t>(k)] += std::complex<double>(1e-9, 1e-9);
    }
  }
  SparseLU lu;
  lu.analyze(net.num_nodes(), net.col_ptr(), net.row_idx());
  if (!lu.factor(values)) throw Error("CalcVoltageBases: the zero-load network is singular");
  std::vector<std::complex<double>> v = net.source_currents();
  lu.solve(v.data());
  circuit->bus_kv_base_ln.clear();
  for (const BusInfo& bus : net.buses()) {
    if (bus.nodes.empty()) continue;
    const double kv_ll =
        std::abs(v[static_cast<size_t>(bus.nodes.front())]) * std::sqrt(3.0) / 1000.0;
    double best = bases.front();
    double best_err = std::fabs(1.0 - kv_ll / best);
    for (double b : bases) {
      const double err = std::fabs(1.0 - kv_ll / b);
      if (err < best_err) {
        best_err = err;
        best = b;
      }
    }
    circuit->bus_kv_base_ln[bus.name] = best / std::sqrt(3.0);
  }
  circuit->voltage_bases_calculated = true;
  ++circuit->revision;
}

}  // namespace gridrl::powerflow
