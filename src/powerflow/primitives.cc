#include "powerflow/primitives.h"

#include <cmath>

#include "common/error.h"

namespace gridrl::powerflow {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kSqrt3 = 1.7320508075688772;
const cplx kJ(0.0, 1.0);

// Number of `to` units in one `from` unit; 1 when either is "none" (OpenDSS ConvertLineUnits).
double convert_line_units(model::LengthUnit from, model::LengthUnit to) {
  if (from == model::LengthUnit::kNone || to == model::LengthUnit::kNone) return 1.0;
  return model::meters_per_unit(from) / model::meters_per_unit(to);
}

CMatrix symmetric_from_sequence(int n, cplx self, cplx mutual) {
  CMatrix m = CMatrix::Constant(n, n, mutual);
  for (int i = 0; i < n; ++i) m(i, i) = self;
  return m;
}

CMatrix invert(const CMatrix& m, const std::string& what) {
  Eigen::FullPivLU<CMatrix> lu(m);
  if (!lu.isInvertible()) throw Error(what + ": impedance matrix is singular");
  return lu.inverse();
}

// Per-unit-length series impedance (ohms) and shunt capacitance (nF) of a line.
void line_per_length(const model::Line& line, const model::Circuit& circuit, CMatrix* z,
                     Eigen::MatrixXd* c_nf) {
  const int n = line.nphases;
  if (line.matrices_given) {
    if (line.rmatrix.size() != static_cast<size_t>(n * n) ||
        line.xmatrix.size() != static_cast<size_t>(n * n)) {
      throw Error(line.defined_at, "Line." + line.name + ": rmatrix/xmatrix are not " +
                                       std::to_string(n) + "x" + std::to_string(n));
    }
    *z = CMatrix(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        (*z)(i, j) = cplx(line.rmatrix[i * n + j], line.xmatrix[i * n + j]);
  } else if (n == 1) {
    // A one-phase line uses the positive-sequence values (OpenDSS overwrites Z0 with Z1).
    *z = CMatrix::Constant(1, 1, cplx(line.r1, line.x1));
  } else {
    const cplx z1(line.r1, line.x1), z0(line.r0, line.x0);
    *z = symmetric_from_sequence(n, (2.0 * z1 + z0) / 3.0, (z0 - z1) / 3.0);
  }
  if (line.cmatrix_given) {
    if (line.cmatrix.size() != static_cast<size_t>(n * n)) {
      throw Error(line.defined_at, "Line." + line.name + ": cmatrix has the wrong size");
    }
    *c_nf = Eigen::Map<const Eigen::MatrixXd>(line.cmatrix.data(), n, n).transpose();
    return;
  }
  double c1 = line.c1, c0 = line.c0;
  const bool direct_sequence = line.linecode.empty() && !line.matrices_given;
  if (direct_sequence && !line.c_given) {
    // OpenDSS's default capacitances are per kft; convert them to the line's length unit.
    const double k = convert_line_units(model::LengthUnit::kKft, line.length_units);
    c1 /= k;
    c0 /= k;
  }
  // A matrix-mode LineCode builds its C from C1/C0 without the one-phase rule; lines do.
  const bool code_matrix = !line.linecode.empty() && line.matrices_given;
  if (n == 1 && !code_matrix) {
    *c_nf = Eigen::MatrixXd::Constant(1, 1, c1);
  } else {
    *c_nf = Eigen::MatrixXd::Constant(n, n, (c0 - c1) / 3);
    for (int i = 0; i < n; ++i) (*c_nf)(i, i) = (2 * c1 + c0) / 3;
  }
  (void)circuit;
}

double length_multiplier(const model::Line& line) {
  return line.length / convert_line_units(line.units, line.length_units);
}

}  // namespace

CMatrix line_series_z(const model::Line& line, const model::Circuit& circuit) {
  CMatrix z;
  Eigen::MatrixXd c_nf;
  line_per_length(line, circuit, &z, &c_nf);
  const double fm = circuit.base_frequency_hz / line.base_frequency_hz;
  const double lm = length_multiplier(line);
  if (std::fabs(fm - 1.0) > 1e-12) {
    // Earth-return correction when the circuit runs at another frequency than the line data.
    const double kxg =
        line.xg_ohm / std::log(658.5 * std::sqrt(line.rho_ohm_m / line.base_frequency_hz));
    const double xgmod = line.xg_ohm != 0 ? 0.5 * kxg * std::log(fm) : 0.0;
    for (int i = 0; i < z.rows(); ++i)
      for (int j = 0; j < z.cols(); ++j)
        z(i, j) = cplx(z(i, j).real() + line.rg_ohm * (fm - 1), (z(i, j).imag() - xgmod) * fm);
  }
  return z * lm;
}

CMatrix line_yprim(const model::Line& line, const model::Circuit& circuit) {
  if (!line.geometry.empty()) {
    throw Error(line.defined_at, "Line." + line.name +
                                     ": LineGeometry lines are not supported "
                                     "by the power flow yet; use a LineCode");
  }
  const int n = line.nphases;
  CMatrix z;
  Eigen::MatrixXd c_nf;
  line_per_length(line, circuit, &z, &c_nf);
  const CMatrix z_total = line_series_z(line, circuit);
  const CMatrix y_series = invert(z_total, "Line." + line.name);
  const double fm = circuit.base_frequency_hz / line.base_frequency_hz;
  const double lm = length_multiplier(line);
  const double omega = kTwoPi * line.base_frequency_hz;
  CMatrix y_half = kJ * (c_nf * (omega * 1e-9 * lm * fm / 2.0)).cast<cplx>();
  CMatrix y(2 * n, 2 * n);
  y.topLeftCorner(n, n) = y_series + y_half;
  y.bottomRightCorner(n, n) = y_series + y_half;
  y.topRightCorner(n, n) = -y_series;
  y.bottomLeftCorner(n, n) = -y_series;
  return y;
}

double winding_vbase_v(const model::Transformer& t, int k) {
  const model::Winding& w = t.windings[static_cast<size_t>(k)];
  if (w.conn == model::Connection::kDelta) return w.kv * 1000.0;
  if (t.phases == 2 || t.phases == 3) return w.kv * 1000.0 / kSqrt3;
  return w.kv * 1000.0;
}

namespace {

// Position of the reactance of winding pair (a, b), 0-based a < b, in OpenDSS's XSC order
// (x12 x13 .. x1n x23 .. x2n ..).
size_t xsc_index(int a, int b, int n) {
  size_t idx = 0;
  for (int t = 0; t < a; ++t) idx += static_cast<size_t>(n - 1 - t);
  return idx + static_cast<size_t>(b - a - 1);
}

int delta_direction(const model::Transformer& t) {
  const model::Winding& w1 = t.windings[0];
  const model::Winding& w2 = t.windings[1];
  if (w1.conn == w2.conn) return 1;
  const model::Winding& high = w1.kv >= w2.kv ? w1 : w2;
  const bool high_wye = high.conn == model::Connection::kWye;
  int dir = high_wye ? 1 : -1;
  return t.lead ? -dir : dir;
}

// 0-based conductor the delta winding of phase i (0-based) returns on.
int rotate_phase(int i, int dir, int nphases) {
  int j = i + 1 + dir;  // 1-based
  if (nphases > 2) {
    if (j > nphases) j = 1;
    if (j < 1) j = nphases;
  } else if (j < 1) {
    j = 3;
  }
  return j - 1;
}

int winding_count(const model::Transformer& t) { return static_cast<int>(t.windings.size()); }

// Short-circuit impedances of windings 2..n referred to winding 1, (n-1) x (n-1), in ohms on
// a one-volt base (`zbase`): the diagonal from x1k, the off-diagonal from the other pairs.
CMatrix short_circuit_z(const model::Transformer& t, double zbase) {
  const int nw = winding_count(t);
  std::vector<double> r_pu(static_cast<size_t>(nw));
  for (int k = 0; k < nw; ++k)
    r_pu[static_cast<size_t>(k)] = t.windings[static_cast<size_t>(k)].pct_r / 100.0;
  auto x_pu = [&](int a, int b) { return t.xsc[xsc_index(a, b, nw)] / 100.0; };
  CMatrix zb(nw - 1, nw - 1);
  for (int i = 0; i < nw - 1; ++i) zb(i, i) = cplx(r_pu[0] + r_pu[i + 1], x_pu(0, i + 1)) * zbase;
  for (int i = 0; i < nw - 1; ++i) {
    for (int j = i + 1; j < nw - 1; ++j) {
      const cplx zij = cplx(r_pu[i + 1] + r_pu[j + 1], x_pu(i + 1, j + 1)) * zbase;
      zb(i, j) = zb(j, i) = 0.5 * (zb(i, i) + zb(j, j) - zij);
    }
  }
  return zb;
}

// Admittance between the windings' voltages on a one-volt base, nw x nw: A^T Zb^-1 A with
// A = [-1 | I].
CMatrix per_turn_admittance(const CMatrix& zb_inv, int nw) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(nw - 1, nw);
  for (int i = 0; i < nw - 1; ++i) {
    a(i, 0) = -1;
    a(i, i + 1) = 1;
  }
  return a.transpose().cast<cplx>() * zb_inv * a.cast<cplx>();
}

// OpenDSS's anti-float shunt: a small susceptance at both ends of every winding (and on
// ungrounded wye neutrals) that keeps floating windings solvable.
struct AntiFloat {
  bool present = false;               // ppm_antifloat is not zero
  std::vector<double> b_per_winding;  // siemens, at each end of the winding
};

AntiFloat anti_float(const model::Transformer& t, double va_per_phase) {
  const int nw = winding_count(t);
  const double ppm = t.ppm_antifloat * 1e-6;
  AntiFloat out;
  out.present = ppm != 0;
  out.b_per_winding.assign(static_cast<size_t>(nw), 0.0);
  for (int k = 0; k < nw; ++k) {
    const double vb = winding_vbase_v(t, k);
    out.b_per_winding[static_cast<size_t>(k)] = -ppm * va_per_phase / (2.0 * vb * vb);
  }
  return out;
}

// Terminal admittance of one phase (siemens), 2nw x 2nw: winding k has ends a (2k) and
// b (2k+1); the per-turn admittance is scaled by each winding's base voltage times its tap.
CMatrix phase_terminal_admittance(const model::Transformer& t, const CMatrix& y1v,
                                  const AntiFloat& anti_float) {
  const int nw = winding_count(t);
  std::vector<double> scale(static_cast<size_t>(nw));
  for (int k = 0; k < nw; ++k) {
    double tap = t.windings[static_cast<size_t>(k)].tap;
    if (tap == 0.0) tap = 1e-4;  // a zero tap would divide by zero
    scale[static_cast<size_t>(k)] = winding_vbase_v(t, k) * tap;
  }
  CMatrix yterm = CMatrix::Zero(2 * nw, 2 * nw);
  for (int i = 0; i < nw; ++i) {
    for (int j = 0; j < nw; ++j) {
      const cplx v = y1v(i, j) / (scale[static_cast<size_t>(i)] * scale[static_cast<size_t>(j)]);
      yterm(2 * i, 2 * j) = v;
      yterm(2 * i, 2 * j + 1) = -v;
      yterm(2 * i + 1, 2 * j) = -v;
      yterm(2 * i + 1, 2 * j + 1) = v;
    }
  }
  if (!anti_float.present) return yterm;
  for (int k = 0; k < nw; ++k) {
    yterm(2 * k, 2 * k) += kJ * anti_float.b_per_winding[static_cast<size_t>(k)];
    yterm(2 * k + 1, 2 * k + 1) += kJ * anti_float.b_per_winding[static_cast<size_t>(k)];
  }
  return yterm;
}

// The conductor each winding end of phase `ph` connects to (OpenDSS TermRef): 2k and 2k+1
// are winding k's ends; conductors are numbered winding-major, phases + 1 per winding.
void winding_end_conductors(const model::Transformer& t, int ph, int dir, std::vector<int>* ref) {
  const int nph = t.phases;
  const int nc = nph + 1;
  for (int k = 0; k < winding_count(t); ++k) {
    const model::Winding& w = t.windings[static_cast<size_t>(k)];
    const int base = k * nc;
    int& end_a = (*ref)[static_cast<size_t>(2 * k)];
    int& end_b = (*ref)[static_cast<size_t>(2 * k + 1)];
    if (nph == 1) {
      end_a = base;
      end_b = base + 1;
    } else if (w.conn == model::Connection::kWye) {
      end_a = base + ph;
      end_b = base + nph;
    } else {
      end_a = base + ph;
      end_b = base + rotate_phase(ph, dir, nph);
    }
  }
}

// Each phase's terminal matrix stamped onto the transformer's conductors.
CMatrix stamp_phases(const model::Transformer& t, const CMatrix& yterm) {
  const int nw = winding_count(t);
  const int nc = t.phases + 1;
  const int dir = delta_direction(t);
  CMatrix y = CMatrix::Zero(nw * nc, nw * nc);
  std::vector<int> ref(static_cast<size_t>(2 * nw));
  for (int ph = 0; ph < t.phases; ++ph) {
    winding_end_conductors(t, ph, dir, &ref);
    for (int p = 0; p < 2 * nw; ++p) {
      for (int q = 0; q <= p; ++q) {
        const int rp = ref[static_cast<size_t>(p)], rq = ref[static_cast<size_t>(q)];
        y(rp, rq) += yterm(p, q);
        if (rp != rq) y(rq, rp) += yterm(p, q);
      }
    }
  }
  return y;
}

// Neutral impedance of wye windings (rneut, xneut); a negative rneut means an ungrounded
// neutral, which gets the anti-float shunt instead.
void add_neutral_admittances(const model::Transformer& t, const AntiFloat& anti_float, CMatrix* y) {
  const int nph = t.phases;
  const int nc = nph + 1;
  for (int k = 0; k < winding_count(t); ++k) {
    const model::Winding& w = t.windings[static_cast<size_t>(k)];
    if (w.conn != model::Connection::kWye) continue;
    const int neutral = k * nc + nph;
    if (nph == 1 && neutral >= (k + 1) * nc) continue;
    const int nidx = nph == 1 ? k * nc + 1 : neutral;
    if (w.rneut >= 0) {
      (*y)(nidx, nidx) +=
          (w.rneut == 0 && w.xneut == 0) ? cplx(1e6, 0) : 1.0 / cplx(w.rneut, w.xneut);
    } else if (anti_float.present) {
      (*y)(nidx, nidx) += kJ * anti_float.b_per_winding[static_cast<size_t>(k)];
    }
  }
}

}  // namespace

CMatrix transformer_yprim(const model::Transformer& t, bool include_shunt) {
  const int nw = winding_count(t);
  const std::string label = "Transformer." + t.name;
  const double va_per_phase = t.windings[0].kva * 1000.0 / t.phases;
  if (!(va_per_phase > 0)) throw Error(t.defined_at, label + ": winding 1 kVA must be positive");
  const double zbase = 1.0 / va_per_phase;  // ohms on a one-volt base
  CMatrix y1v = per_turn_admittance(invert(short_circuit_z(t, zbase), label), nw);
  if (include_shunt && nw >= 2) {
    // Magnetizing branch: across winding 2 (OpenDSS: "closest to the core").
    y1v(1, 1) += cplx(t.pct_noloadloss / 100.0 / zbase, -t.pct_imag / 100.0 / zbase);
  }
  const AntiFloat shunts = anti_float(t, va_per_phase);
  CMatrix y = stamp_phases(t, phase_terminal_admittance(t, y1v, shunts));
  add_neutral_admittances(t, shunts, &y);
  return y;
}

CMatrix transformer_noload_yprim(const model::Transformer& t) {
  const int nw = winding_count(t);
  const int nc = t.phases + 1;
  const double va_per_phase = t.windings[0].kva * 1000.0 / t.phases;
  if (nw < 2 || !(va_per_phase > 0)) return CMatrix::Zero(nw * nc, nw * nc);
  const double zbase = 1.0 / va_per_phase;
  CMatrix y1v = CMatrix::Zero(nw, nw);
  y1v(1, 1) = cplx(t.pct_noloadloss / 100.0 / zbase, -t.pct_imag / 100.0 / zbase);
  return stamp_phases(t, phase_terminal_admittance(t, y1v, AntiFloat{}));
}

CMatrix vsource_yprim(const model::Vsource& v, CVector* source_voltages) {
  const int n = v.phases;
  const double kv = v.base_kv;
  const double f = n == 1 ? 1.0 : kSqrt3;
  double r1 = v.r1_ohm, x1 = v.x1_ohm, r0 = v.r0_ohm, x0 = v.x0_ohm;
  using Z = model::Vsource::ZSpec;
  if (v.zspec == Z::kMvasc || v.zspec == Z::kIsc) {
    double mvasc3 = v.mvasc3, mvasc1 = v.mvasc1;
    if (v.zspec == Z::kIsc) {
      mvasc3 = kSqrt3 * kv * v.isc3_a / 1000.0;
      mvasc1 = f * kv * v.isc1_a / 1000.0;
    }
    if (!(mvasc3 > 0) || !(mvasc1 > 0)) {
      throw Error(v.defined_at, "Vsource." + v.name + ": short-circuit level must be positive");
    }
    x1 = kv * kv / mvasc3 / std::sqrt(1.0 + 1.0 / (v.x1r1 * v.x1r1));
    r1 = x1 / v.x1r1;
    const double isc1 = mvasc1 * 1000.0 / (f * kv);
    // Z0 so that |2 Z1 + Z0| = 3 V / Isc1 with X0/R0 fixed: the larger root of a quadratic.
    const double qa = 1.0 + v.x0r0 * v.x0r0;
    const double qb = 4.0 * (r1 + x1 * v.x0r0);
    const double vs = 3.0 * kv * 1000.0 / (f * isc1);
    const double qc = 4.0 * (r1 * r1 + x1 * x1) - vs * vs;
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0) throw Error(v.defined_at, "Vsource." + v.name + ": inconsistent MVAsc1/Isc1");
    r0 = std::max((-qb + std::sqrt(disc)) / (2 * qa), (-qb - std::sqrt(disc)) / (2 * qa));
    x0 = r0 * v.x0r0;
  } else if (n == 1) {
    r0 = r1;
    x0 = x1;
  }
  const cplx z1(r1, x1), z0(r0, x0);
  const CMatrix z = symmetric_from_sequence(n, (2.0 * z1 + z0) / 3.0, (z0 - z1) / 3.0);
  const CMatrix ys = invert(z, "Vsource." + v.name);
  CMatrix y(2 * n, 2 * n);
  y.topLeftCorner(n, n) = ys;
  y.bottomRightCorner(n, n) = ys;
  y.topRightCorner(n, n) = -ys;
  y.bottomLeftCorner(n, n) = -ys;
  const double vmag =
      n == 1 ? kv * v.pu * 1000.0
             : kv * v.pu * 1000.0 / (2.0 * std::sin((180.0 / n) * 3.14159265358979323846 / 180.0));
  source_voltages->resize(n);
  for (int i = 0; i < n; ++i) {
    const double ang = (v.angle_deg - i * 360.0 / n) * 3.14159265358979323846 / 180.0;
    (*source_voltages)(i) = std::polar(vmag, ang);
  }
  return y;
}

namespace {

// Capacitor/reactor stamp: wye, a branch y from each phase to its bus2 conductor (2 x n);
// delta (OpenDSS's form, 1 x n): 2y on the diagonal and -y between every pair of phases.
CMatrix branch_yprim(int n, cplx y, bool wye) {
  if (wye) {
    CMatrix m = CMatrix::Zero(2 * n, 2 * n);
    for (int i = 0; i < n; ++i) {
      m(i, i) += y;
      m(i + n, i + n) += y;
      m(i, i + n) -= y;
      m(i + n, i) -= y;
    }
    return m;
  }
  CMatrix m = CMatrix::Constant(n, n, -y);
  for (int i = 0; i < n; ++i) m(i, i) = 2.0 * y;
  return m;
}

}  // namespace

CMatrix capacitor_yprim(const model::Capacitor& c, double frequency_hz) {
  const int n = c.phases;
  const bool wye = c.conn == model::Connection::kWye;
  const double phase_kv = (wye && (n == 2 || n == 3)) ? c.kv / kSqrt3 : c.kv;
  const double omega = kTwoPi * frequency_hz;
  cplx y_branch(0, 0);
  const size_t steps = c.cuf_given ? c.cuf.size() : c.kvar.size();
  for (size_t s = 0; s < steps; ++s) {
    if (s < c.states.size() && c.states[s] == 0) continue;
    // OpenDSS sizes every step from the first step's kvar.
    const double cap_f =
        c.cuf_given ? c.cuf[s] * 1e-6 : (c.kvar[0] / n) / (omega * phase_kv * phase_kv * 1000.0);
    cplx y = kJ * omega * cap_f;
    const double r = s < c.r_ohm.size() ? c.r_ohm[s] : 0.0;
    const double xl = s < c.xl_ohm.size() ? c.xl_ohm[s] : 0.0;
    if (r + std::fabs(xl) > 0 && cap_f > 0) y = 1.0 / (cplx(r, xl) + 1.0 / y);
    y_branch += y;
  }
  return branch_yprim(n, y_branch, wye);
}

CMatrix reactor_yprim(const model::Reactor& r, double frequency_hz) {
  const int n = r.phases;
  const bool wye = r.conn == model::Connection::kWye;
  cplx z;
  if (r.rx_given && r.x_ohm != 0) {
    z = cplx(r.r_ohm, r.x_ohm);
  } else {
    const double phase_kv = (wye && (n == 2 || n == 3)) ? r.kv / kSqrt3 : r.kv;
    const double x = phase_kv * phase_kv * 1000.0 / (r.kvar / n);
    z = cplx(r.r_ohm, x);
  }
  (void)frequency_hz;
  return branch_yprim(n, 1.0 / z, wye);
}

CMatrix load_yprim(const model::Load& load, cplx branch_admittance, int conductors) {
  const cplx yb = branch_admittance;
  CMatrix y = CMatrix::Zero(conductors, conductors);
  for (int i = 0; i < load.phases; ++i) {
    const int a = i;
    const int b = load.conn == model::Connection::kWye ? load.phases : (i + 1) % conductors;
    y(a, a) += yb;
    y(b, b) += yb;
    y(a, b) -= yb;
    y(b, a) -= yb;
  }
  return y;
}

}  // namespace gridrl::powerflow
