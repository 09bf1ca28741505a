#include "powerflow/time_controls.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "powerflow/inv_controls.h"

namespace gridrl::powerflow {
namespace {

double seconds_of(const model::SolutionTime& t) { return t.hour * 3600.0 + t.sec; }

// A control's delay starts at the step's clock; as dss_capi's TControlQueue.Push, seconds
// beyond the hour are carried into it before the time is formed.
model::SolutionTime due_time(const model::SolutionTime& now, double delay_s) {
  model::SolutionTime t = now;
  t.sec += delay_s;
  while (t.sec > 3600.0) {
    ++t.hour;
    t.sec -= 3600.0;
  }
  return t;
}

void refuse_unsupported(const model::Circuit& c) {
  using T = model::CapControl::Type;
  for (const model::CapControl& cc : c.capcontrols.items()) {
    if (cc.enabled && (cc.type == T::kPf || cc.type == T::kTime)) {
      throw Error(cc.defined_at, "CapControl." + cc.name + ": type " +
                                     (cc.type == T::kPf ? "PF" : "time") +
                                     " is not supported (voltage, current and kvar are)");
    }
  }
}

// TRegControlObj.ComputeTimeDelay.
double regcontrol_delay_s(const model::RegControl& rc, double v_control) {
  if (!rc.inverse_time) return rc.delay_s;
  return rc.delay_s / std::min(10.0, 2.0 * std::fabs(rc.vreg - v_control) / rc.band);
}

}  // namespace

TimeControls::TimeControls(const model::Circuit& circuit)
    : regs_(circuit.regcontrols.size()), caps_(circuit.capcontrols.size()) {
  for (size_t k = 0; k < caps_.size(); ++k) {
    caps_[k].last_open_s = -circuit.capcontrols.items()[k].dead_time_s;
  }
}

int TimeControls::push(const model::SolutionTime& now, double delay_s, Device device,
                       size_t control) {
  Action a;
  a.due = due_time(now, delay_s);
  a.time_s = seconds_of(a.due);
  a.handle = ++next_handle_;
  a.device = device;
  a.control = control;
  // Before the first action due at the same time or later (TControlQueue.Push).
  auto at = std::find_if(queue_.begin(), queue_.end(),
                         [&](const Action& q) { return a.time_s <= q.time_s; });
  queue_.insert(at, a);
  return a.handle;
}

void TimeControls::remove(int handle) {
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(),
                              [&](const Action& a) { return a.handle == handle; }),
               queue_.end());
}

// TRegControlObj.Sample: queue or drop a change of direction (reverse power); arm once when
// out of band; disarm (and drop the armed action) when back in band. The pending change
// follows every sample, armed or not.
void TimeControls::sample_regcontrol(PowerFlow* pf, size_t k, const model::SolutionTime& now) {
  RegState& st = regs_[k];
  model::RegControl& rc = pf->circuit().regcontrols.items()[k];
  if (!rc.enabled) return;
  if (rc.max_tap_change <= 0) {
    st.pending_pu = 0;
    return;
  }
  const ReverseCheck check = regulator_reverse_check(*pf, k);
  if (check == ReverseCheck::kQueue || (rc.reverse_pending && st.reverse_handle == 0)) {
    // (A change left pending by a static solve is queued again from now.)
    rc.reverse_pending = true;
    st.reverse_handle = push(now, rc.rev_delay_s, Device::kRegReverse, k);
  } else if (check == ReverseCheck::kDrop) {
    rc.reverse_pending = false;
    remove(st.reverse_handle);
    st.reverse_handle = 0;
  }
  const TapNeed need = regulator_need(*pf, k);
  if (!need.active) return;
  if (need.to_neutral) {
    // Reverse neutral: an armed control keeps its change; otherwise arm for tapdelay.
    if (!st.armed) {
      st.pending_pu = need.change_pu;
      if (need.change_pu != 0) {
        st.handle = push(now, rc.tap_delay_s, Device::kRegControl, k);
        st.armed = true;
      }
    }
    return;
  }
  if (!need.out_of_band) {
    st.pending_pu = 0;
    if (st.armed) remove(st.handle);
    st.armed = false;
    st.handle = 0;
    return;
  }
  st.pending_pu = need.change_pu;
  if (need.change_pu != 0 && !st.armed && need.can_move) {
    st.handle = push(now, regcontrol_delay_s(rc, need.v_control), Device::kRegControl, k);
    st.armed = true;
  }
}

// TCapControlObj.Sample: arm for the change wanted; disarm when none is wanted any more.
void TimeControls::sample_capcontrol(const PowerFlow& pf, size_t k,
                                     const model::SolutionTime& now) {
  CapState& st = caps_[k];
  const model::CapControl& cc = const_cast<PowerFlow&>(pf).circuit().capcontrols.items()[k];
  if (!cc.enabled) return;
  bool keeps_pending = false;
  const CapChange wanted = capcontrol_need(pf, k, &keeps_pending);
  if (!keeps_pending) st.pending = wanted;
  if (st.pending != CapChange::kNone && !st.armed) {
    double delay_s = cc.delay_off_s;
    if (st.pending == CapChange::kClose) {
      const double since_open_s = seconds_of(now) - st.last_open_s;
      delay_s = since_open_s < cc.dead_time_s
                    ? std::max(cc.delay_s, cc.dead_time_s + cc.delay_s - since_open_s)
                    : cc.delay_s;
    }
    st.handle = push(now, delay_s, Device::kCapControl, k);
    st.armed = true;
  }
  if (st.armed && st.pending == CapChange::kNone) {
    remove(st.handle);
    st.armed = false;
  }
}

// TRegControlObj.DoPendingAction, TIMEDRIVEN: one tap towards the pending change, then again
// after tapdelay while some of it is left.
void TimeControls::act_regcontrol(PowerFlow* pf, size_t k, const model::SolutionTime& now,
                                  ControlSummary* summary) {
  RegState& st = regs_[k];
  if (st.pending_pu == 0) {
    st.armed = false;
    return;
  }
  const double inc = regulator_tap_increment(pf->circuit(), k);
  const double change = st.pending_pu > 0 ? inc : -inc;
  st.pending_pu -= change;
  if (std::fabs(st.pending_pu) < 0.9 * inc) st.pending_pu = 0;
  const TapMove m = move_tap(pf, k, change);
  if (m.after != m.before) {
    summary->actions.push_back("RegControl." + pf->circuit().regcontrols.items()[k].name +
                               ": tap " + (change > 0 ? "+1" : "-1") + " (" +
                               std::to_string(m.before) + " -> " + std::to_string(m.after) + ")");
  }
  if (st.pending_pu != 0) {
    push(now, pf->circuit().regcontrols.items()[k].tap_delay_s, Device::kRegControl, k);
  } else {
    st.armed = false;
  }
}

// TCapControlObj.DoPendingAction: one step in or out as wanted now, then disarmed.
void TimeControls::act_capcontrol(PowerFlow* pf, size_t k, const model::SolutionTime& now,
                                  ControlSummary* summary) {
  CapState& st = caps_[k];
  const model::Circuit& c = pf->circuit();
  const model::CapControl& cc = c.capcontrols.items()[k];
  const model::Capacitor& cap = c.capacitors.items()[c.capacitors.position(cc.capacitor)];
  const bool single_step = cap.states.size() == 1;
  const bool was_closed = capacitor_steps_in(cap) > 0;
  if (st.pending != CapChange::kNone && switch_capacitor(pf, k, st.pending)) {
    summary->actions.push_back("CapControl." + cc.name +
                               (st.pending == CapChange::kClose ? ": step in" : ": step out"));
    // OpenDSS notes the opening time of single-step banks only.
    if (st.pending == CapChange::kOpen && single_step && was_closed) {
      st.last_open_s = seconds_of(now);
    }
  }
  st.armed = false;
}

void TimeControls::do_action(PowerFlow* pf, const Action& a, const model::SolutionTime& now,
                             ControlSummary* summary) {
  if (a.device == Device::kRegControl) {
    act_regcontrol(pf, a.control, now, summary);
  } else if (a.device == Device::kRegReverse) {
    regs_[a.control].reverse_handle = 0;
    const std::string did = regulator_reverse(&pf->circuit().regcontrols.items()[a.control]);
    if (!did.empty()) summary->actions.push_back(did);
  } else if (a.device == Device::kInvControl) {
    act_invcontrol(pf, a.control, iteration_, &summary->actions);
  } else {
    act_capcontrol(pf, a.control, now, summary);
  }
}

bool TimeControls::do_due_actions(PowerFlow* pf, const model::SolutionTime& now,
                                  ControlSummary* summary) {
  const double now_s = seconds_of(now);
  bool any = false;
  while (!queue_.empty() && queue_.front().time_s <= now_s) {
    const Action a = queue_.front();
    queue_.erase(queue_.begin());
    do_action(pf, a, now, summary);
    any = true;
  }
  return any;
}

bool TimeControls::do_nearest_actions(PowerFlow* pf, model::SolutionTime* now,
                                      ControlSummary* summary) {
  if (queue_.empty()) return false;
  *now = queue_.front().due;
  do_due_actions(pf, *now, summary);
  return true;
}

ControlSummary TimeControls::solve_step(PowerFlow* pf, const SolveOptions& options,
                                        model::SolutionTime* clock) {
  const model::Circuit& c = pf->circuit();
  const bool event_driven = c.settings.control_mode == model::ControlMode::kEvent;
  model::SolutionTime& now = *clock;  // Event mode moves it
  refuse_unsupported(c);
  if (regs_.size() != c.regcontrols.size() || caps_.size() != c.capcontrols.size()) {
    throw Error("TimeControls: the circuit's controls changed; build a new one");
  }
  ControlSummary summary;
  const int max_rounds = c.settings.max_control_iterations;
  bool done = false;
  for (int round = 1; !done; ++round) {
    summary.last = pf->solve(options);
    summary.control_iterations = round;
    summary.total_iterations += summary.last.iterations;
    if (!summary.last.converged()) return summary;
    if (round >= max_rounds) break;
    for (size_t k = 0; k < regs_.size(); ++k) sample_regcontrol(pf, k, now);
    for (size_t k = 0; k < caps_.size(); ++k) sample_capcontrol(*pf, k, now);
    iteration_ = round;
    for (size_t k = 0; k < c.invcontrols.size(); ++k) {
      const int pushes = sample_invcontrol(pf, k, round);
      for (int n = 0; n < pushes; ++n) push(now, 0, Device::kInvControl, k);
    }
    done =
        event_driven ? !do_nearest_actions(pf, &now, &summary) : !do_due_actions(pf, now, &summary);
  }
  summary.controls_settled = done;
  return summary;
}

}  // namespace gridrl::powerflow
