// The engineering model: OpenDSS elements as typed records with OpenDSS's defaults,
// in the units OpenDSS uses for each property (kV, kW, kvar, ohms, per-unit-length values).
// Names are lower-case. Nothing here knows about node numbering or matrices.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"

namespace gridrl::model {

// A terminal's connection: bus name and the nodes its conductors attach to, as written
// ("650.1.2.3" -> bus "650", nodes {1,2,3}); empty nodes mean "the default 1..n".
struct BusConnection {
  std::string bus;
  std::vector<int> nodes;
};
// `what` ("bus1 of line.l1") names the property in messages.
BusConnection parse_bus_connection(const std::string& text, const SourceLocation& where,
                                   const std::string& what = "bus");

enum class Connection { kWye, kDelta };

// Length units of lines and line codes.
enum class LengthUnit { kNone, kMile, kKft, kKm, kMeter, kFoot, kInch, kCm, kMm };
LengthUnit parse_length_unit(const std::string& text, const SourceLocation& where);
// Metres per unit; kNone counts as 1 ("the same unit as the impedance data").
double meters_per_unit(LengthUnit unit);

struct ElementCommon {
  std::string name;
  SourceLocation defined_at;
  bool enabled = true;
};

// Impedance data shared by Line and LineCode: sequence values or full matrices
// (per unit length of `units`), capacitances in nF per unit length.
struct ImpedanceData {
  int nphases = 3;
  double r1 = 0.0580, x1 = 0.1206, r0 = 0.1784, x0 = 0.4047;  // ohm per unit length
  double c1 = 3.4, c0 = 1.6;                                  // nF per unit length
  bool matrices_given = false;                    // true once rmatrix/xmatrix (or cmatrix) was set
  std::vector<double> rmatrix, xmatrix, cmatrix;  // n*n row-major, when given
  bool cmatrix_given = false;
  bool c_given = false;  // c1/c0/b1/b0/cmatrix given (else OpenDSS's default C applies)
  LengthUnit units = LengthUnit::kNone;
  double base_frequency_hz = 60.0;
  double rg_ohm = 0.01805, xg_ohm = 0.155081;  // earth-return terms (ohm per unit length)
  double rho_ohm_m = 100.0;
  bool kron = false;
  int neutral = 0;  // conductor that is the neutral for Kron reduction (0 = last)
  // Ratings (amps): an EnergyMeter's overload registers compare the branch current with them.
  double normamps = 400, emergamps = 600;
};

struct LineCode : ElementCommon, ImpedanceData {};

struct WireData : ElementCommon {
  double rdc = -1, rac = -1;  // ohm per r_units
  LengthUnit r_units = LengthUnit::kNone;
  double gmr = -1;  // in gmr_units
  LengthUnit gmr_units = LengthUnit::kNone;
  double radius = -1;  // in radius_units
  LengthUnit radius_units = LengthUnit::kNone;
  double diameter = -1;
  double normamps = 400, emergamps = 600;
};

struct LineGeometry : ElementCommon {
  int nconds = 3;
  int nphases = 3;
  std::vector<double> x, h;        // per conductor, in units
  std::vector<std::string> wires;  // WireData name per conductor
  LengthUnit units = LengthUnit::kFoot;
  bool reduce = false;
  int active_cond = 1;
  // Ratings a Line with this geometry takes: given, else the first wire's with a positive one
  // (OpenDSS's TLineGeometryObj); 0 until then.
  double normamps = 0, emergamps = 0;
};

struct Line : ElementCommon, ImpedanceData {
  BusConnection bus1, bus2;
  bool bus2_given = false;
  std::string linecode;
  std::string geometry;
  double length = 1.0;  // in `length_units` (or `units` when given)
  LengthUnit length_units = LengthUnit::kNone;
  bool is_switch = false;
  bool phases_given = false;
  bool impedance_given_directly = false;  // r1/x1/.../matrix set on the line itself
  double earth_model_unused = 0;
};

struct Winding {
  BusConnection bus;
  Connection conn = Connection::kWye;
  double kv = 12.47;
  double kva = 1000;
  double tap = 1.0;    // per unit
  double pct_r = 0.2;  // percent on this winding's kVA
  double rneut = -1, xneut = 0;
  double max_tap = 1.1, min_tap = 0.9;
  int num_taps = 32;
};

struct Transformer : ElementCommon {
  int phases = 3;
  std::vector<Winding> windings = std::vector<Winding>(2);
  int active_winding = 0;              // 0-based: the winding `wdg=` selected
  double xhl = 7, xht = 35, xlt = 30;  // percent on winding 1 kVA
  // Short-circuit reactances of all winding pairs in percent, ordered x12 x13 .. x1n x23 ..;
  // what the model uses. XHL/XHT/XLT are copied in at the end of an edit that named one.
  std::vector<double> xsc = {7};
  double pct_imag = 0, pct_noloadloss = 0;
  double ppm_antifloat = 1;
  std::string bank, xfmrcode;
  bool sub = false;
  bool lead = false;  // LeadLag=lead (Euro): reverses the delta direction
  // Ratings in kVA (normhkva, emerghkva); negative: 1.1 and 1.5 x winding 1's kVA, what
  // OpenDSS sets again whenever winding 1's kVA is given.
  double norm_hkva = -1, emerg_hkva = -1;
};

struct XfmrCode : Transformer {};

struct Capacitor : ElementCommon {
  BusConnection bus1, bus2;
  bool bus2_given = false;
  int phases = 3;
  std::vector<double> kvar = {1200};  // per step, total over phases
  double kv = 12.47;
  Connection conn = Connection::kWye;
  std::vector<double> r_ohm = {0}, xl_ohm = {0};  // per step series R and XL
  std::vector<double> cuf;                        // microfarads per step, when given
  std::vector<double> cmatrix;                    // microfarads, when given
  std::vector<int> states = {1};                  // step in (1) or out (0)
  int numsteps = 1;
  bool cuf_given = false;
};

struct Reactor : ElementCommon {
  BusConnection bus1, bus2;
  bool bus2_given = false;
  int phases = 3;
  double kvar = 100, kv = 12.47;
  Connection conn = Connection::kWye;
  double r_ohm = 0, x_ohm = 0;
  bool rx_given = false;
  bool parallel = false;
  std::vector<double> rmatrix, xmatrix;
};

struct Vsource : ElementCommon {
  BusConnection bus1, bus2;
  bool bus2_given = false;
  int phases = 3;
  double base_kv = 115, pu = 1.0, angle_deg = 0;
  double frequency_hz = 60;
  double mvasc3 = 2000, mvasc1 = 2100, x1r1 = 4, x0r0 = 3;
  double isc3_a = 10000, isc1_a = 10500;
  double r1_ohm = 1.65, x1_ohm = 6.6, r0_ohm = 1.9, x0_ohm = 5.7;
  double base_mva = 100;
  enum class ZSpec { kMvasc, kIsc, kOhms } zspec = ZSpec::kMvasc;
};

enum class LoadModel { kConstPQ = 1, kConstZ = 2, kMotor = 3, kCvr = 4, kConstI = 5, kZIP = 8 };

// What loads and PV systems share: one terminal (bus1) of `phases` phases, wye or delta.
struct ShuntDevice : ElementCommon {
  BusConnection bus1;
  int phases = 3;
  double kv = 12.47;  // line-to-line for 2- and 3-phase devices, as OpenDSS rates them
  Connection conn = Connection::kWye;
};

struct Load : ShuntDevice {
  double kw = 10, kvar = 5.0;
  double pf = 0.88;
  bool pf_given = false;  // pf set after any kvar: OpenDSS's PFSpecified (useactual shapes' Q)
  double kva = 0;
  // Which pair defines the load (the last of pf / kvar / kVA given wins, as in OpenDSS).
  enum class Spec { kKwPf, kKwKvar, kKvaPf } spec = Spec::kKwPf;
  int model = 1;
  double vminpu = 0.95, vmaxpu = 1.05, vlowpu = 0.5;
  // Unserved-energy limits (vminnorm, vminemerg); 0: the circuit's NormVminpu / EmergVminpu.
  double vmin_normal = 0, vmin_emerg = 0;
  double cvr_watts = 1, cvr_vars = 2;
  std::vector<double> zipv;
  // Shape names. Setting daily while yearly is unset also sets yearly (OpenDSS's yearly
  // shape defaults to the daily one named first).
  std::string yearly, daily, duty;
  // OpenDSS's status: fixed loads ignore shapes and LoadMult; exempt ones ignore LoadMult
  // except in yearly runs (model::load_nominal_factor).
  enum class Status { kVariable, kFixed, kExempt } status = Status::kVariable;
  std::string growth;  // GrowthShape name; empty: the circuit's default growth rate
  double pct_mean = 50, pct_std = 10;
};

// The load's kW and kvar after OpenDSS's kW/kvar/pf/kVA precedence rules.
void load_kw_kvar(const Load& load, double* kw, double* kvar);

// Ends an edit of a load as OpenDSS's TLoadObj.RecalcElementData does: the pair that defines
// the load fills in the other values, so that a later edit naming only one of them starts from
// these. After kW + kvar, pf becomes kW/kVA times sign(kW kvar), which a later kW-only edit
// then uses; after kVA + pf, kW and kvar are the products.
void end_load_edit(Load& load);

// A PV system as OpenDSS's PVSystem (dss_capi's PVsystem.pas): a panel of Pmpp kW at 1 kW/m2
// and 25 C behind an inverter of kVA, a P/Q injection whose power model/pv_output.h computes.
struct PVSystem : ShuntDevice {
  double kva = 500, pmpp = 500;
  double pu_pmpp = 1.0;       // %Pmpp / 100: the inverter's kW limit as a share of Pmpp
  double irradiance = 1;      // kW/m2, multiplied by the irradiance shape's value in time
  double temperature_c = 25;  // panel temperature when no temperature shape applies
  double pf = 1.0;
  double kvar = 0;
  bool kvar_given = false;  // OpenDSS's varMode: kvar (true) or pf (false), whichever was last
  double pct_cutin = 20, pct_cutout = 20;  // percent of kVA, compared with the panel's kW
  // kvarMax (generation) and kvarMaxAbs (absorption), kvar; follow kVA until given.
  double kvar_max = 500, kvar_max_abs = 500;
  bool kvar_max_given = false, kvar_max_abs_given = false;
  bool var_follow_inverter = false;  // no kvar while the inverter is off
  bool watt_priority = false, pf_priority = false;
  // %PminNoVars: no kvar below this kW (percent of Pmpp); %PminkvarMax: below this kW the kvar
  // limits ramp down in proportion to kW. 0 (the default): off.
  double pct_pmin_no_vars = 0, pct_pmin_kvar_max = 0;
  double vminpu = 0.9, vmaxpu = 1.1;
  int model = 1;
  // Irradiance shapes (LoadShape names): daily; yearly and duty fall back to daily when empty.
  std::string yearly, daily, duty;
  std::string tyearly, tdaily, tduty;  // temperature shapes (TShape names), likewise
  std::string eff_curve;               // XYCurve: efficiency (pu) vs panel kW / kVA
  std::string p_t_curve;               // XYCurve: Pmpp factor (pu) vs temperature (C)
  double duty_start_h = 0;             // offset into the yearly and duty shapes, hours
  // OpenDSS's InverterON: every evaluation of the output (end of an edit, each solve and time
  // step) moves it through the cut-in/cut-out hysteresis; it starts on.
  bool inverter_on = true;
  // Set by an InvControl in volt-watt mode (OpenDSS's VWmode and kWRequested): the AC power is
  // then min(panel x efficiency, kw_requested), not capped at Pmpp x %Pmpp. The InvControl
  // sets vw_mode when it samples and clears it at the end of each time step.
  bool vw_mode = false;
  double kw_requested = 0;
  // OpenDSS's kvar_out after the last evaluation: in kvar mode below %PminkvarMax and under
  // both %PminNoVars and the cut-out's AC power, OpenDSS leaves kvar_out as it was.
  double kvar_out = 0;
  // What the controlling InvControl wrote into the PVSystem's state variables at its last
  // sample (OpenDSS's Vreg, VVOperation and VWOperation; 9999 until one does, as OpenDSS
  // starts them): the per-unit voltage on its curves' x axis; volt-var's state (-1 absorbing,
  // 1 injecting, 0 within 0.005 pu of none, +-0.2 at a kvar limit, +-0.6 held by
  // wattPriority); volt-watt's (1 limiting, 0 not). A Monitor in mode 3 records them.
  double reported_vreg_pu = 9999, reported_vv_operation = 9999, reported_vw_operation = 9999;
  double rated_vdc_v = 8000;  // kVDC: only reported (state variable "Rated VDC")
  std::string dynamic_eq;     // DynamicEq: a DynamicExp's name; it replaces the state variables
};

struct RegControl : ElementCommon {
  std::string transformer;
  int winding = 1;
  double vreg = 120, band = 3, ptratio = 60;
  double ctprim = 300, r = 0, x = 0;
  double ldc_z = 0;            // Beckwith line-drop compensation: |V| - |I| ldc_z instead of R + jX
  std::string bus;             // remote regulated bus, optional
  double remote_ptratio = 60;  // the PT ratio at `bus` (setting ptratio resets it)
  double delay_s = 15, tap_delay_s = 2;
  bool inverse_time = false;  // delay / min(10, 2 |vreg - v| / band) in time mode
  int max_tap_change = 16;
  double vlimit = 0;
  int pt_phase = 1;     // 1..n, or -1 = max, -2 = min
  int tap_winding = 0;  // 0: same as `winding`
  // Reverse power (dss_capi's reverse and cogeneration modes). reversible=yes: when the power
  // through the monitored winding has run backwards by more than rev_threshold_kw for
  // rev_delay_s, the regulator regulates the other side (rev_vreg, rev_band, rev_r, rev_x);
  // cogen=yes: it keeps looking forward but regulates to the reverse settings; rev_neutral=yes:
  // in either, it runs its tap to neutral instead. Without a remote `bus` only.
  bool reversible = false, cogen = false, rev_neutral = false;
  double rev_vreg = 120, rev_band = 3, rev_r = 0, rev_x = 0, rev_ldc_z = 0;
  double rev_threshold_kw = 100, rev_delay_s = 60;
  // Control state carried between solves, as OpenDSS keeps it in the RegControl object:
  // InReverseMode, InCogenMode and ReversePending (a change of mode is queued).
  bool in_reverse_mode = false, in_cogen_mode = false, reverse_pending = false;
};

// What an InvControl keeps per controlled PVSystem between control iterations and time steps
// (dss_capi's TInvVars, the fields volt-var and volt-watt use), with OpenDSS's initial values.
struct InvControlState {
  size_t pv = 0;                            // index into Circuit::pvsystems
  double v_prior_pu = 0, v_present_pu = 0;  // FAvgpVpuPrior, FPresentVpu
  double q_old_kvar = -1;                   // QOldVV
  double q_desired_kvar = 0;                // QDesiredVV
  double q_output_pu = 0;                   // Qoutputpu (= QoutputVVpu)
  double q_desire_end_pu = 0, q_desire_vv_pu = 0, q_desire_limited_pu = 0;
  double q_headroom = 0, q_headroom_neg = 0;
  double p_base = 0, p_limit_vw_pu = 0, p_limit_limited_pu = 0, p_limit_end_pu = 0;
  double p_limit_vw_kw = 0, p_old_vw_pu = 0;
  double kw_out_desired = 0;
  double delta_q_factor = 0.5, delta_p_factor = 0.5;  // the adaptive factors
  double delta_v_old = -1;                            // shared by both adaptive factors
  bool flag_vw_operates = false;
  // FVVOperation and FVWOperation: the state flags the last action left (see
  // PVSystem::reported_vv_operation), 0 again when a sample queues a change and at each step's end.
  double vv_operation = 0, vw_operation = 0;
  bool pending = false;
  // The PVSystem as the last sample read it (UpdateDERParameters).
  double kw = 0, kvar = 0, kva = 0, kvar_limit = 0, kvar_limit_neg = 0;
  double current_kvar_limit = 0, current_kvar_limit_neg = 0;  // in force (PvOutput's)
  double pmpp = 0, pu_pmpp = 0, panel_kw = 0, eff_factor = 1, vbase_v = 0;
  bool inverter_on = true, var_follow_inverter = false, watt_priority = false;
  // The rolling average of the monitored voltage (volts) over the time steps (TRollAvgWindow:
  // samples and their durations, running sums, full once the window is covered).
  std::vector<double> window_v, window_s;
  double window_sum = 0, window_time_sum = 0;
  bool window_full = false;
};

// An InvControl (dss_capi's InvControl.pas) on PVSystems: volt-var, volt-watt, or both
// (CombiMode=VV_VW). powerflow/inv_controls.h runs it.
struct InvControl : ElementCommon {
  // The PVSystems named (lower case, without the class), as given; empty: every PVSystem
  // enabled when the InvControl is defined.
  std::vector<std::string> der_list;
  enum class Mode { kNone, kVoltVar, kVoltWatt } mode = Mode::kNone;
  bool vv_vw = false;                     // CombiMode=VV_VW (Mode= clears it)
  std::string vvc_curve, voltwatt_curve;  // XYCurve names
  enum class CurveXRef { kRated, kAvg, kRavg } curve_x_ref = CurveXRef::kRated;
  int avg_window_s = 1;                             // avgwindowlen, whole seconds
  double delta_q_factor = -1, delta_p_factor = -1;  // -1: OpenDSS's adaptive factor
  double voltage_change_tolerance = 1e-4, var_change_tolerance = 0.025;
  double active_p_change_tolerance = 0.01;
  bool ref_var_max = false;  // RefReactivePower=VARMAX (else VARAVAL)
  enum class WattAxis { kPAvailable, kPmpp, kPctPmpp, kKvaRating } watt_axis = WattAxis::kPmpp;
  int mon_phase = -1;  // monVoltageCalc: -1 AVG, -2 MAX, -3 MIN, else the phase (1-based)
  bool event_log = false;
  // Run-time state: the controlled PVSystems (resolved at the end of the edit that made or
  // re-listed them) and what the control keeps for each.
  bool resolved = false;
  std::vector<InvControlState> ders;
};

struct CapControl : ElementCommon {
  std::string element;  // "line.l1"
  int terminal = 1;
  std::string capacitor;
  enum class Type { kCurrent, kVoltage, kKvar, kPf, kTime } type = Type::kCurrent;
  double ptratio = 60, ctratio = 60;
  double on_setting = 300, off_setting = 200;
  double delay_s = 15, delay_off_s = 15;
  double dead_time_s = 300;  // time mode: no switching in sooner than this after an opening
  bool volt_override = false;
  double vmax = 126, vmin = 115;
  int pt_phase = 1, ct_phase = 1;
};

struct LoadShape : ElementCommon {
  int npts = 0;             // 0: not given
  double interval_h = 1.0;  // 0: variable interval (`hour` gives each point's time)
  std::vector<double> mult, qmult, hours;
  std::string mult_source;      // the data file mult was read from; empty for inline values
  bool use_actual = false;      // mult (and qmult) are kW (kvar), not multipliers of the load's
  double pbase = 0, qbase = 0;  // action=normalize divides by these (0: the largest |value|)
};

// LoadShape action=normalize, as TLoadShapeObj.Normalize: the first npts mult values divided by
// pbase (or, when pbase <= 0, by their largest magnitude), qmult likewise by qbase, and
// useactual off. A shape of zeros stays as it is.
void normalize_shape(LoadShape* shape);

// A shape's (P, Q) factor at `hour`, as OpenDSS's TLoadShapeObj.GetMultAtHour:
// - no points: (1, 1); one point: that point;
// - fixed interval: point round(hour / interval) (halves to even), 1-based, wrapping around
//   (index mod npts, 0 meaning the last point): the value is held, never interpolated;
// - variable interval (hour=): hour wraps modulo the last point's hour; a point within 1e-5 h
//   is taken as is, between two points the value is interpolated linearly (before the first
//   point, where OpenDSS reads outside its array, the first point is taken);
// Q is qmult where given, else mult (0 for useactual shapes).
struct ShapeFactor {
  double p = 1, q = 1;
};
ShapeFactor shape_factor_at(const LoadShape& shape, double hour);
// The number of points a time solution uses: npts when given (the first npts values), else
// the number of mult values.
size_t shape_points(const LoadShape& shape);
// Throws Error at the shape's definition when it cannot be used in a time solution: no mult,
// fewer mult (qmult, hour) values than npts, hours not increasing, non-finite values.
void check_shape_for_time(const LoadShape& shape);

// A Monitor records its element's terminal after every time step (OpenDSS's TMonitorObj):
// mode 0 voltages and currents of each conductor, 1 each conductor's power, 2 the tap of a
// transformer winding (the terminal), 3 a PVSystem's state variables, 6 a capacitor's step
// states.
struct Monitor : ElementCommon {
  std::string element;  // "line.l1": class and name, lower case
  int terminal = 1;
  // OpenDSS's mode: the base mode (the low four bits) plus masks for modes 0 and 1.
  static constexpr int kBaseModeBits = 15;
  static constexpr int kSequence = 16;    // symmetrical components
  static constexpr int kMagnitudes = 32;  // the first number of each pair only
  static constexpr int kOnePair = 64;     // one pair (with kMagnitudes: one number)
  int mode = 0;
  bool vi_polar = true;   // mode 0: magnitude and angle (degrees), else real and imaginary
  bool p_polar = true;    // mode 1: kVA and angle, else kW and kvar
  bool residual = false;  // mode 0: the sum of the phases' voltages and currents too

  // Of a mode with its masks: the base mode, and which of kMagnitudes and kOnePair it has
  // (both, one or 0).
  static constexpr int base_of(int mode) { return mode & kBaseModeBits; }
  static constexpr int reduction_of(int mode) { return mode & (kMagnitudes | kOnePair); }
  int base_mode() const { return base_of(mode); }
  int reduction() const { return reduction_of(mode); }
};

// An XYCurve (dss_capi's XYcurve.pas): y against x, for a PVSystem's EffCurve and P-TCurve.
struct XYCurve : ElementCommon {
  int npts = 0;  // 0: not given
  std::vector<double> x, y;
  std::string source;  // the csvfile the points were read from; empty for inline values
  // OpenDSS's LastValueAccessed (0-based): the point the next curve_y_resuming starts from;
  // back to the first point whenever the curve's points are given.
  size_t last_accessed = 0;
};

// The number of points a lookup uses: npts when given, else the number of x values.
size_t curve_points(const XYCurve& curve);
// Throws Error at the curve's definition when it cannot be used: no points, fewer x or y
// values than npts (OpenDSS fills the missing ones with zeros), x and y of different lengths
// without npts, x not increasing, non-finite values.
void check_curve(const XYCurve& curve);
// y at `x` as TXYcurveObj.GetYValue: one point gives its y; between two points the line
// through them; beyond the first or last point the line through the first or last two
// (extrapolated); within 1e-5 of a point (after the first) that point's y.
double curve_y_at(const XYCurve& curve, double x);
// y at `x` exactly as TXYcurveObj.GetYValue with its memory (what InvControls read their
// curves with): the search resumes after the point the last lookup ended at unless x is below
// that point, so a point just below x is not snapped to (the line through it and the next is
// taken); curve.last_accessed moves to where this lookup ends.
double curve_y_resuming(XYCurve& curve, double x);

// A TShape (dss_capi's TempShape.pas): temperatures in time, C.
struct TShape : ElementCommon {
  int npts = 0;             // 0: not given
  double interval_h = 1.0;  // 0: variable interval (`hour` gives each point's time)
  std::vector<double> temp, hours;
  std::string source;  // the csvfile the values were read from; empty for inline values
};

// The number of points a lookup uses: npts when given, else the number of temp values.
size_t tshape_points(const TShape& shape);

// Yearly load growth (OpenDSS's GrowthShape): each point a calendar (or study) year and the
// multiplier of the year before's load from that year on (1.025: 2.5% a year).
struct GrowthShape : ElementCommon {
  int npts = 0;  // 0: not given
  std::vector<double> years, mults;
};
// The load multiplier of year `year` (TGrowthShapeObj.GetMult): 1 up to the first point's
// year; then the product of each year's multiplier since it (the last point's from there on).
// Throws Error at the shape's definition when its years and multipliers do not pair up.
double growth_multiplier(const GrowthShape& shape, int year);
// Throws Error at the shape's definition when it cannot be used in a time solution (as
// check_shape_for_time does for LoadShapes).
void check_tshape_for_time(const TShape& shape);
// The temperature at `hour`, as TTShapeObj.GetTemperature: a fixed interval holds point
// round(hour / interval) as LoadShapes do; a variable one wraps modulo the last hour and
// interpolates, extrapolating before the first point from the first two.
double temperature_at(const TShape& shape, double hour);

// An EnergyMeter integrates the power into its element's terminal and over its zone (every
// branch downstream of that terminal) after every sampled time step (OpenDSS's
// TEnergyMeterObj; powerflow/energy_meters.h).
struct EnergyMeter : ElementCommon {
  std::string element;  // "line.l1": class and name, lower case ("" until given)
  int terminal = 1;
  double kva_normal = 0, kva_emerg = 0;  // zone limits (kVAnormal, kVAemerg); 0: branch ratings
  bool local_only = false;               // overloads of the metered element only, no zone load
  bool excess = true;  // option E (default): EEN/UE is the excess load, T: all of it
  bool radial = true;  // option R (default): largest overload in the zone, M: sum
  bool voltage_ue_only =
      false;  // option V: load EEN/UE from voltage only, C (default): also overloads
  bool losses = true, line_losses = true, xfmr_losses = true, seq_losses = true,
       three_phase_losses = true, vbase_losses = true;
  int clears = 0;  // action=clear count: the recorder resets this meter when it changes
};

// Classes parsed for completeness that do not change a snapshot power flow.
struct PassiveElement : ElementCommon {
  std::string class_name;
};

}  // namespace gridrl::model
