// PPO's settings, each declared once (common/setting.h): its key in policy.json's "ppo" object,
// its `gridrl train` option, its help and its range. The JSON mapping (rl/settings.h), the CLI
// options (app/cmd_train.cc), IsValid's ranges and docs/learning.md's table come from
// visit_ppo_options; adding a setting is one entry there.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "common/setting.h"

namespace gridrl::rl {

// Whose reward an agent's advantage is computed from.
//   global  the paper's: every agent is credited with the system-wide reward R (one critic
//           head, one ratio for the joint action)
//   local   agent i with its own terms r_i = R_V,i + mu_i R_P,i (R is their mean): a critic
//           head, GAE, advantage and PPO ratio per agent (MAPPO-style per-agent credit)
enum class RewardMode { kGlobal, kLocal };
RewardMode parse_reward_mode(const std::string& text);  // throws Error
const char* reward_mode_name(RewardMode mode);
// The enum's names for the CLI (app/setting_options.h), found by argument-dependent lookup.
inline std::vector<std::string> names_of(RewardMode) { return {"global", "local"}; }
inline const char* name_of(RewardMode mode) { return reward_mode_name(mode); }
inline void parse_name(const std::string& text, RewardMode* mode) {
  *mode = parse_reward_mode(text);
}

// How the dead-band actor's gain caps are spread over the agents (rl::stable_gain_caps).
//   uniform    one cap for every agent: the starting rule's gains scaled together
//   per-agent  where the uniform caps would lower the rule: agent j's in inverse proportion
//              to how far its own power moves the agents' voltages (the column sums of X_Q
//              and X_P, as voltvar-stable's gains), then scaled together to the fraction of
//              the stability edge; elsewhere the uniform caps
enum class GainCapShape { kUniform, kPerAgent };
GainCapShape parse_gain_cap_shape(const std::string& text);  // throws Error
const char* gain_cap_shape_name(GainCapShape shape);
inline std::vector<std::string> names_of(GainCapShape) { return {"uniform", "per-agent"}; }
inline const char* name_of(GainCapShape shape) { return gain_cap_shape_name(shape); }
inline void parse_name(const std::string& text, GainCapShape* shape) {
  *shape = parse_gain_cap_shape(text);
}

// Every PPO setting with its default: the paper's appendix for the batch sizes, standard PPO
// (CleanRL's ppo_continuous_action) for the rest; visit_ppo_options says what each means.
struct PpoOptions {
  int steps_per_update = 2048;
  int num_envs = 4;
  int minibatch_size = 16;
  int epochs = 10;
  double clip_coef = 0.2;
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double actor_lr = 3e-4;
  double critic_lr = 3e-4;
  double adam_eps = 1e-5;
  double vf_coef = 0.5;
  double ent_coef = 0.0;
  double max_grad_norm = 0.5;
  bool norm_adv = true;
  bool clip_vloss = false;
  double init_log_std = 0.0;
  bool autograd_update = false;
  int update_shards = 1;
  RewardMode reward = RewardMode::kGlobal;
  double neighbor_weight = 0.0;
  double gain_budget = 0.0;
  GainCapShape gain_caps = GainCapShape::kUniform;
  bool bootstrap_truncated = false;

  // Every field in its range (visit_ppo_options), the steps divisible by the environments, a
  // minibatch no larger than the buffer, shards no more than a minibatch's samples and only
  // with the closed-form gradient, a neighbour weight only with the local reward; else why not.
  bool IsValid(std::string* error) const;
};

// Each field of PpoOptions once, field(Setting, member), in the order `train --help` lists
// them. Options is PpoOptions or const PpoOptions.
template <class Options, class Field>
void visit_ppo_options(Options& o, Field&& field) {
  static_assert(std::is_same_v<std::remove_const_t<Options>, PpoOptions>);
  // The paper's appendix: 512-2048 steps per update (2048: about 20 episodes), minibatches of
  // 16 samples, 10 epochs.
  field(Setting("steps_per_update")
            .cli("--steps-per-update", "Environment steps per PPO update (paper: 512-2048)")
            .at_least(1, "environment steps per update"),
        o.steps_per_update);
  field(Setting("num_envs")
            .cli("--num-envs",
                 "Parallel environments sharing those steps (must divide them; under mpirun, "
                 "divisible by the number of processes)")
            .at_least(1, "parallel environments"),
        o.num_envs);
  field(Setting("minibatch_size")
            .cli("--minibatch-size", "Samples per minibatch (paper: 16)")
            .at_least(1, "samples per minibatch"),
        o.minibatch_size);
  field(Setting("epochs")
            .cli("--epochs", "Passes over the buffer per update (paper: 10)")
            .at_least(1, "passes over the buffer per update"),
        o.epochs);
  field(Setting("clip_coef")
            .cli("--clip-coef", "PPO ratio clip epsilon")
            .above(0, "PPO's ratio clip epsilon"),
        o.clip_coef);
  // Standard PPO: the 100-step episodes make a horizon of ~100 steps the natural one.
  field(Setting("gamma").cli("--gamma", "Discount factor").within(0, 1, "the discount factor"),
        o.gamma);
  field(Setting("gae_lambda")
            .cli("--gae-lambda", "GAE lambda")
            .within(0, 1, "GAE's bias-variance trade-off"),
        o.gae_lambda);
  field(Setting("actor_lr")
            .cli("--actor-lr", "Adam learning rate of the policy")
            .above(0, "the policy's Adam step size"),
        o.actor_lr);
  field(Setting("critic_lr")
            .cli("--critic-lr", "Adam learning rate of the critic")
            .above(0, "the critic's Adam step size"),
        o.critic_lr);
  // CleanRL's epsilon: PyTorch's 1e-8 is less stable.
  field(Setting("adam_eps").cli("--adam-eps", "Adam epsilon").above(0, "Adam's epsilon"),
        o.adam_eps);
  field(Setting("vf_coef")
            .cli("--vf-coef", "Weight of the value loss")
            .at_least(0, "the value loss's weight in the joint loss"),
        o.vf_coef);
  // 0 as in CleanRL's continuous-action PPO.
  field(Setting("ent_coef")
            .cli("--ent-coef", "Weight of the entropy bonus")
            .at_least(0, "the entropy bonus's weight"),
        o.ent_coef);
  field(Setting("max_grad_norm")
            .cli("--max-grad-norm", "Clip of the joint gradient norm (actor and critic)")
            .above(0, "the clip of the joint gradient norm"),
        o.max_grad_norm);
  field(Setting("norm_adv")
            .cli("--norm-adv", "Normalize advantages per minibatch (true/false)")
            .true_or_false(),
        o.norm_adv);
  // Off: the plain MSE of Schulman et al.; on: clipped like the policy, as CleanRL.
  field(Setting("clip_vloss")
            .cli("--clip-vloss", "Clip the value update too (true/false)")
            .true_or_false(),
        o.clip_vloss);
  // train leaves it unset (NaN) until the policy kind is known: rl::default_init_log_std.
  field(Setting("init_log_std")
            .cli("--init-log-std",
                 "Initial log-std of every action (default: 0 for the paper's networks, -2.5 "
                 "for deadband)")
            .finite("the initial log-std of every action")
            .default_shown_as(""),
        o.init_log_std);
  // The minibatch gradient through LibTorch's autograd instead of its closed form
  // (ppo_gradient.h): the same numbers to float rounding, ~5x slower at n = 16.
  field(Setting("autograd_update")
            .cli("--autograd-update",
                 "Minibatch gradients through LibTorch autograd instead of the closed form "
                 "(same numbers to float rounding, slower)"),
        o.autograd_update);
  // The gradient of each minibatch as the sum of this many fixed parts (sharded_step.h):
  // the numbers depend on it, never on how many processes compute the parts.
  field(Setting("update_shards")
            .cli("--update-shards",
                 "Compute each minibatch's gradient in this many equal parts, summed in a fixed "
                 "order (1: whole). Under mpirun -np P with a multiple of P, each process does "
                 "its share of every optimizer step; the numbers depend on the parts, never on "
                 "P. Pays with large minibatches (e.g. 256), not the paper's 16 "
                 "(docs/distributed.md)")
            .at_least(1, "parts of each minibatch's gradient"),
        o.update_shards);
  field(Setting("reward").cli(
            "--reward",
            "Credit assignment: global (the paper: every agent learns from the system-wide "
            "reward) or local (each agent from its own R_V,i + mu R_P,i, with its own critic "
            "head and advantage)"),
        o.reward);
  // Local only: agent i's reward also gets this weight times the electrically weighted mean
  // of the other agents' voltage terms (neighbour_reward.h).
  field(Setting("neighbor_weight")
            .cli("--neighbor-weight",
                 "With --reward local: agent i's reward also counts this weight times the mean "
                 "of the other agents' voltage penalties, weighted by how much i's reactive "
                 "power moves their voltage (0: its own terms only)")
            .within(0, 10, "the weight of the other agents' voltage penalties"),
        o.neighbor_weight);
  // Deadband only (deadband_actor.h, stable_gain_caps; control/stability.h). train leaves it
  // unset (NaN) until the policy kind is known: rl::default_gain_budget.
  field(Setting("gain_budget")
            .cli("--gain-budget",
                 "deadband: cap the gains at this fraction of the stability edge of the loop the "
                 "starting rule makes on the feeder, from its sensitivities (docs/stability.md; "
                 "in [0, 1)). Default 0.7 for deadband; 0: no caps")
            .at_least_below(0, 1,
                            "the fraction of the stability edge the gains may reach; 0: no caps")
            .default_shown_as(""),
        o.gain_budget);
  // Deadband with a budget only. train leaves it at the policy kind's default unless given
  // (rl::default_gain_caps); an older policy.json without it was trained with uniform caps.
  field(Setting("gain_caps")
            .cli("--gain-caps",
                 "deadband: how the gain caps are spread over the agents: per-agent (where the "
                 "rule's gains must be lowered, each agent's cap in inverse proportion to how far "
                 "its own power moves the agents' voltages, so weakly coupled inverters keep "
                 "their speed; elsewhere as uniform) or uniform (one factor for all). Default "
                 "per-agent (docs/stability.md)")
            .default_shown_as(""),
        o.gain_caps);
  // Off: an episode's last step is terminal whatever ended it (the paper's PPO); on: where its
  // steps ran out (not a power-flow failure) the value of the state it ended in is added,
  // discounted, to that step's reward, as Stable-Baselines3 does for time limits. train leaves
  // it at the policy kind's default unless given: rl::default_bootstrap_truncated.
  field(Setting("bootstrap_truncated")
            .cli("--bootstrap-truncated",
                 "Where an episode ends because its steps ran out, add gamma times the critic's "
                 "value of its last state to the last reward, instead of treating the end as "
                 "terminal (true/false). Default true for deadband, false for the paper's "
                 "networks (decentralized, centralized)")
            .true_or_false()
            .default_shown_as(""),
        o.bootstrap_truncated);
}

}  // namespace gridrl::rl
