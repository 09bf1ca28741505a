// The neighbour term of the local reward (--neighbor-weight): agent i's reward also counts
// the weighted mean of the other agents' voltage penalties, weighted by how much i's reactive
// power moves their voltage.
#pragma once

#include <vector>

namespace gridrl::rl {

// The spatial discount of the neighbour reward term: from a voltage sensitivity matrix
// m[i * n + j] = dV_j / dQ_i (PvEnv::voltage_sensitivity), w[i * n + j] = max(0, m_ij / m_ii)
// for j != i, 0 on the diagonal, each row scaled to sum 1 (a row of zeros stays zero). In a
// radial feeder m_ij / m_ii is the share of i's path reactance that j's path shares: 1 for an
// agent on the same service, falling with electrical distance.
std::vector<double> neighbour_coupling(const std::vector<double>& m, int n);

// rewards += weight x coupling x voltage_terms for each of `envs` environments (rewards and
// voltage_terms: envs x n, coupling: n x n).
void add_neighbour_terms(const std::vector<double>& coupling, int n, int envs, double weight,
                         const double* voltage_terms, double* rewards);

}  // namespace gridrl::rl
