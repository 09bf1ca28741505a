#include "powerflow/controls.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/strings.h"
#include "powerflow/inv_controls.h"

namespace gridrl::powerflow {
namespace {

using model::ElementClass;

struct PendingAction {
  double delay_s = 0;
  enum class Kind { kTap, kReverse, kCapacitor, kInvControl } kind = Kind::kTap;
  size_t control = 0;
  double amount = 0;  // tap change in per unit (taps), or +1/-1 capacitor step
};

// TRegControlObj.Sample: a queued change of direction (reverse power) and a tap change. In
// static mode the clock stands still, so a change queued in an earlier round is due after
// its delay as one queued now.
void sample_regcontrol(PowerFlow* pf, size_t k, std::vector<PendingAction>* pending) {
  model::RegControl& rc = pf->circuit().regcontrols.items()[k];
  const ReverseCheck check = regulator_reverse_check(*pf, k);
  if (check == ReverseCheck::kQueue) rc.reverse_pending = true;
  if (check == ReverseCheck::kDrop) rc.reverse_pending = false;
  if (rc.reverse_pending) {
    PendingAction a;
    a.kind = PendingAction::Kind::kReverse;
    a.control = k;
    a.delay_s = rc.rev_delay_s;
    pending->push_back(a);
  }
  const TapNeed need = regulator_need(*pf, k);
  if (!need.out_of_band || need.change_pu == 0 || !need.can_move) return;
  PendingAction a;
  a.kind = PendingAction::Kind::kTap;
  a.control = k;
  a.delay_s = need.to_neutral ? rc.tap_delay_s : rc.delay_s;
  a.amount = need.change_pu;
  pending->push_back(a);
}

std::string apply_tap(PowerFlow* pf, const PendingAction& a) {
  const model::RegControl& rc = pf->circuit().regcontrols.items()[a.control];
  const double inc = regulator_tap_increment(pf->circuit(), a.control);
  // Static mode moves 70% of the computed change, at least one step, at most maxtapchange
  // (dss_capi's TRegControlObj.AtLeastOneTap).
  int steps = static_cast<int>(std::trunc(0.7 * std::fabs(a.amount) / inc));
  steps = std::min(std::max(steps, 1), rc.max_tap_change);
  const TapMove m = move_tap(pf, a.control, std::copysign(steps * inc, a.amount));
  return "RegControl." + rc.name + ": tap " + (a.amount > 0 ? "+" : "-") + std::to_string(steps) +
         " (" + std::to_string(m.before) + " -> " + std::to_string(m.after) + ")";
}

bool sample_capcontrol(const PowerFlow& pf, size_t k, PendingAction* action) {
  const CapChange change = capcontrol_need(pf, k);
  if (change == CapChange::kNone) return false;
  const model::CapControl& cc = const_cast<PowerFlow&>(pf).circuit().capcontrols.items()[k];
  action->kind = PendingAction::Kind::kCapacitor;
  action->control = k;
  action->amount = change == CapChange::kClose ? +1 : -1;
  action->delay_s = change == CapChange::kClose ? cc.delay_s : cc.delay_off_s;
  return true;
}

std::string apply_capacitor(PowerFlow* pf, const PendingAction& a) {
  switch_capacitor(pf, a.control, a.amount > 0 ? CapChange::kClose : CapChange::kOpen);
  const model::CapControl& cc = pf->circuit().capcontrols.items()[a.control];
  return "CapControl." + cc.name + (a.amount > 0 ? ": step in" : ": step out");
}

}  // namespace

ControlSummary solve_with_controls(PowerFlow* pf, const SolveOptions& options) {
  ControlSummary summary;
  const model::Circuit& c = pf->circuit();
  const bool controls_on = c.settings.control_mode == model::ControlMode::kStatic;
  const int max_rounds = c.settings.max_control_iterations;
  for (int round = 1;; ++round) {
    summary.last = pf->solve(options);
    summary.control_iterations = round;
    summary.total_iterations += summary.last.iterations;
    if (!summary.last.converged() || !controls_on) return summary;
    std::vector<PendingAction> pending;
    for (size_t k = 0; k < c.regcontrols.size(); ++k) sample_regcontrol(pf, k, &pending);
    for (size_t k = 0; k < c.capcontrols.size(); ++k) {
      PendingAction a;
      if (sample_capcontrol(*pf, k, &a)) pending.push_back(a);
    }
    // InvControls act without delay (TControlElem's TimeDelay 0).
    for (size_t k = 0; k < c.invcontrols.size(); ++k) {
      if (sample_invcontrol(pf, k, round) > 0) {
        PendingAction a;
        a.kind = PendingAction::Kind::kInvControl;
        a.control = k;
        pending.push_back(a);
      }
    }
    if (pending.empty()) return summary;
    if (round >= max_rounds) {
      summary.controls_settled = false;
      return summary;
    }
    double soonest = std::numeric_limits<double>::infinity();
    for (const PendingAction& a : pending) soonest = std::min(soonest, a.delay_s);
    for (const PendingAction& a : pending) {
      if (a.delay_s != soonest) continue;
      if (a.kind == PendingAction::Kind::kInvControl) {
        act_invcontrol(pf, a.control, round, &summary.actions);
        continue;
      }
      if (a.kind == PendingAction::Kind::kReverse) {
        const std::string did = regulator_reverse(&pf->circuit().regcontrols.items()[a.control]);
        if (!did.empty()) summary.actions.push_back(did);
        continue;
      }
      summary.actions.push_back(a.kind == PendingAction::Kind::kTap ? apply_tap(pf, a)
                                                                    : apply_capacitor(pf, a));
    }
  }
}

}  // namespace gridrl::powerflow
