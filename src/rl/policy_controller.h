// A trained policy as a control::Controller, so `evaluate --controller policy:DIR` runs it
// like any baseline: deterministic (the Gaussian's mean), through the environment's integral
// controller (incremental() is true). Each agent's action depends on its own state only when
// the policy is decentralized.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "control/baselines.h"
#include "rl/networks.h"
#include "rl/settings.h"

namespace gridrl::rl {

class PolicyController : public control::Controller {
 public:
  // Reads DIR/policy.json and the actor of DIR/checkpoint.pt; throws Error naming the file
  // (or saying that DIR holds no trained policy).
  explicit PolicyController(const std::string& dir);

  std::string name() const override { return "policy:" + dir_; }
  // Checks the environment's agents are the policy's (same load names, same order).
  void reset(const env::PvEnv& env) override;
  void act(const env::PvEnv& env, double* p_kw, double* q_kvar) override;
  bool incremental() const override { return true; }
  void act_incremental(const env::PvEnv& env, double* actions) override;
  // A decentralized policy's law, numerically: the steepest slope of each agent's mean action
  // in its own voltage over 0.85 .. 1.15 pu (steps of 0.005 pu) and its derivative in its own
  // s_P at the present state, through the environment's integral controller. False for the
  // centralized actor (not a local law).
  bool loop_slopes(const env::PvEnv& env, control::LoopSlopes* out) const override;

  const TrainSettings& settings() const { return settings_; }
  const std::vector<std::string>& load_names() const { return load_names_; }
  const Actor& actor() const { return *actor_; }
  // The mean action for an observation [2n] (double in, double out).
  void mean_action(const double* observation, double* actions) const;

 private:
  std::string dir_;
  TrainSettings settings_;
  std::vector<std::string> load_names_;
  std::unique_ptr<Actor> actor_;
  std::vector<float> obs_f_;
};

}  // namespace gridrl::rl
