// Primitive admittance matrices (Yprim) of OpenDSS's power-delivery elements and sources, in
// siemens, following OpenDSS's element models (see docs/validation.md for the sources of each
// formula). Conductor order: terminal-major, i.e. index = terminal * conductors + conductor.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "model/circuit.h"

namespace gridrl::powerflow {

using cplx = std::complex<double>;
using CMatrix = Eigen::MatrixXcd;
using CVector = Eigen::VectorXcd;

// Yprim of a line: 2 terminals x nphases conductors (pi model).
CMatrix line_yprim(const model::Line& line, const model::Circuit& circuit);
// Series impedance per phase pair, ohms, for the whole line (used for reports and tests).
CMatrix line_series_z(const model::Line& line, const model::Circuit& circuit);

// Yprim of a transformer: windings x (phases + 1) conductors. `include_shunt` adds the
// magnetizing branch (the power flow uses it; the zero-load voltage-base solve does not).
CMatrix transformer_yprim(const model::Transformer& t, bool include_shunt);
// The magnetizing branch's part of transformer_yprim alone (OpenDSS's YPrim_Shunt of a
// transformer): what its no-load losses flow through.
CMatrix transformer_noload_yprim(const model::Transformer& t);
// Winding voltage base in volts (tap not included), as OpenDSS defines it.
double winding_vbase_v(const model::Transformer& t, int winding);

// Vsource: 2 terminals x phases. Also returns the open-circuit source voltages (volts).
CMatrix vsource_yprim(const model::Vsource& v, CVector* source_voltages);

// Shunt/series capacitor: wye 2 x phases (bus2 side), delta 1 x phases.
CMatrix capacitor_yprim(const model::Capacitor& c, double frequency_hz);
CMatrix reactor_yprim(const model::Reactor& r, double frequency_hz);

// A load's constant admittance: `branch_admittance` (siemens) from each phase to the neutral
// (wye) or to the next phase (delta), over its `conductors` (one terminal).
CMatrix load_yprim(const model::Load& load, cplx branch_admittance, int conductors);

}  // namespace gridrl::powerflow
