// RegControl and CapControl in OpenDSS's time-driven control mode (Set ControlMode=Time), as
// dss_capi runs them: a control queue of actions due at a time, carried from one time step to
// the next, and control state (armed, the pending change) that lives as long as the circuit.
//
// Each time step (TSolutionObj.SolveSnap with TIMEDRIVEN): solve; every control samples;
// every action due at or before the step's time is done; re-solve while one was done, up to
// MaxControlIter solves. A RegControl out of band arms once, for `delay` s (divided by
// min(10, 2 |vreg - v| / band) with inversetime=yes); when that comes due it moves one tap in
// the direction still wanted, then another every `tapdelay` s while a change is pending;
// back in band it disarms. A CapControl arms for `delay` (switching in; at least DeadTime
// after its last opening) or `delayoff` (out); when due it switches one step with the change
// wanted then (none: nothing). With hourly steps and the default delays (15 s, 2 s) this is
// at most one tap per regulator per step, which is what makes a day in time mode differ from
// one in static mode. An InvControl queues its action (powerflow/inv_controls.h) without delay,
// so that it acts in the same control iteration.
//
// ControlMode=Event runs the same queue event by event (TSolutionObj.DoControlActions,
// EVENTDRIVEN; TControlQueue.DoNearestActions): after each sample the clock moves to the first
// queued action's time, however far ahead, and every action due by then is done; the step ends
// when the queue is empty (or at MaxControlIter). The moved clock is the one the next time
// step advances from and the one monitors record; the loads keep the step's values (OpenDSS
// updates them once per step). An InvControl's actions, queued without delay, come due at once.
//
//   TimeControls controls(circuit);
//   ControlSummary s = controls.solve_step(&pf, options, &circuit.settings.time);
#pragma once

#include <cstddef>
#include <vector>

#include "powerflow/controls.h"
#include "powerflow/solver.h"

namespace gridrl::powerflow {

class TimeControls {
 public:
  explicit TimeControls(const model::Circuit& circuit);

  // One time step at clock `*now` (the controls' delays count from it; in Event mode it moves
  // to each action's time). Throws Error for a control gridrl cannot run in time or event mode
  // (a PF or time CapControl).
  [[nodiscard]] ControlSummary solve_step(PowerFlow* pf, const SolveOptions& options,
                                          model::SolutionTime* now);

  size_t queued_actions() const { return queue_.size(); }

 private:
  enum class Device { kRegControl, kRegReverse, kCapControl, kInvControl };
  struct Action {
    model::SolutionTime due;  // hour and seconds, seconds past the hour carried into it
    double time_s = 0;        // hour x 3600 + seconds, as OpenDSS's TimeRecToTime
    int handle = 0;
    Device device = Device::kRegControl;
    size_t control = 0;
  };
  struct RegState {
    bool armed = false;
    double pending_pu = 0;   // PendingTapChange
    int handle = 0;          // the action armed by the delay (not the tapdelay ones)
    int reverse_handle = 0;  // the queued change of direction (RegControl::reverse_pending)
  };
  struct CapState {
    bool armed = false;
    CapChange pending = CapChange::kNone;
    int handle = 0;
    double last_open_s = 0;  // when the bank last opened (DeadTime counts from it)
  };

  int push(const model::SolutionTime& now, double delay_s, Device device, size_t control);
  void remove(int handle);
  void sample_regcontrol(PowerFlow* pf, size_t k, const model::SolutionTime& now);
  void sample_capcontrol(const PowerFlow& pf, size_t k, const model::SolutionTime& now);
  // Does every action due at `now`; false when none was.
  bool do_due_actions(PowerFlow* pf, const model::SolutionTime& now, ControlSummary* summary);
  // Event mode: moves `*now` to the first action's time and does every action due by then;
  // false when the queue is empty.
  bool do_nearest_actions(PowerFlow* pf, model::SolutionTime* now, ControlSummary* summary);
  void do_action(PowerFlow* pf, const Action& a, const model::SolutionTime& now,
                 ControlSummary* summary);
  void act_regcontrol(PowerFlow* pf, size_t k, const model::SolutionTime& now,
                      ControlSummary* summary);
  void act_capcontrol(PowerFlow* pf, size_t k, const model::SolutionTime& now,
                      ControlSummary* summary);

  int iteration_ = 0;          // the control iteration of the step being solved (1 first)
  std::vector<Action> queue_;  // in time order; an action goes before others due at its time
  int next_handle_ = 0;
  std::vector<RegState> regs_;
  std::vector<CapState> caps_;
};

}  // namespace gridrl::powerflow
