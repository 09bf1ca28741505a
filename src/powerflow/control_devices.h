// What a RegControl or a CapControl sees after a converged solution and what it does to its
// device, shared by the static control loop (controls.h) and the time-driven control queue
// (time_controls.h). Each reading follows dss_capi's Sample of the control; each action its
// DoPendingAction.
#pragma once

#include <cstddef>
#include <string>

#include "powerflow/solver.h"

namespace gridrl::powerflow {

// A RegControl's reading (TRegControlObj.Sample) in the mode it is in: forward, reverse
// (the reverse settings, the tap moving the other way) or cogeneration (forward with the
// reverse settings).
struct TapNeed {
  bool active = false;       // enabled, its transformer enabled, maxtapchange > 0
  bool out_of_band = false;  // |vreg - v| > band / 2, or v above vlimit (or, to neutral, a change)
  double change_pu = 0;      // the tap change wanted: whole increments, signed for the tap winding
  bool can_move = false;     // the tap is not at its limit in that direction
  double v_control = 0;      // the compared voltage (120 V scale, after line-drop compensation)
  // revneutral=yes in reverse or cogeneration mode: the change runs the tap to 1.0 pu, is
  // queued after tapdelay rather than delay, and an armed control keeps its change.
  bool to_neutral = false;
};
[[nodiscard]] TapNeed regulator_need(const PowerFlow& pf, size_t regcontrol);

// A reversible (or cogen) RegControl's check of the power through its monitored winding, the
// start of TRegControlObj.Sample: queue a change of mode (the power has run the other way
// than the control is looking by more than revthreshold), drop a queued one (it came back), or
// nothing. Reads RegControl::reverse_pending; the caller keeps the queue and the flag.
enum class ReverseCheck { kNothing, kQueue, kDrop };
[[nodiscard]] ReverseCheck regulator_reverse_check(const PowerFlow& pf, size_t regcontrol);

// The queued change of mode coming due (ACTION_REVERSE): reverse mode toggles (cogeneration
// mode with cogen=yes), if the change is still pending. Returns what it did, for the action
// log ("RegControl.r1: reverse mode on"; empty when nothing was pending).
std::string regulator_reverse(model::RegControl* rc);

// The per-unit size of one tap step of the winding RegControl `regcontrol` moves.
[[nodiscard]] double regulator_tap_increment(const model::Circuit& c, size_t regcontrol);

struct TapMove {
  double before = 0, after = 0;  // per-unit tap of the moved winding
};
// Moves the regulated tap by `change_pu`, kept within [MinTap, MaxTap], and updates the
// transformer's primitive in the power flow.
TapMove move_tap(PowerFlow* pf, size_t regcontrol, double change_pu);

// A CapControl's reading (TCapControlObj.Sample): the change it wants. Voltage override
// (voltoverride=yes, any type but voltage) takes precedence; then its type's test: voltage
// switches in below ONsetting and out above OFFsetting, current and kvar the other way round;
// a closed bank with steps left switches in one more when the ON test holds. `keeps_pending`
// (optional) is set when OpenDSS would leave the control's earlier pending change as it was
// rather than clear it (a closed current or kvar control with steps left, neither test true).
enum class CapChange { kNone, kOpen, kClose };
[[nodiscard]] CapChange capcontrol_need(const PowerFlow& pf, size_t capcontrol,
                                        bool* keeps_pending = nullptr);

// The voltage RegControl `k` sees (120 V scale, after line-drop compensation).
double regulator_sensed_voltage(const PowerFlow& pf, size_t k);

// The transformer RegControl `rc` controls, and its index in the circuit's transformers.
// Throws Error (at the RegControl's file and line) when it does not exist.
const model::Transformer& controlled_transformer(const model::Circuit& c,
                                                 const model::RegControl& rc, size_t* index);

// One tap step of a winding, per unit: (MaxTap - MinTap) / NumTaps (0 without taps).
[[nodiscard]] double tap_increment(const model::Winding& w);

// The winding (0-based) whose tap RegControl `rc` moves: tapwinding, else its winding.
[[nodiscard]] int regulated_winding(const model::RegControl& rc);

// Tap position of a regulated winding in steps from the centre of its range.
int tap_position(const model::Transformer& t, int winding);

// Steps of a bank in service (0: the bank is open).
[[nodiscard]] int capacitor_steps_in(const model::Capacitor& cap);

// Switches one step of CapControl `capcontrol`'s bank in or out (TCapControlObj's
// DoPendingAction: AddStep, SubtractStep); returns whether a step changed.
bool switch_capacitor(PowerFlow* pf, size_t capcontrol, CapChange change);

}  // namespace gridrl::powerflow
