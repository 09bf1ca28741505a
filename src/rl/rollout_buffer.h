// One iteration's rollout as the update reads it: what collection stores per step and
// environment, and the update's rows built from it (one row per sample, RowLayout).
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace gridrl::rl {

// Where each field of an update row starts, d = 2n, H value heads (1 with the global
// reward: the joint action is scored as one; n with per-agent rewards: head i scores agent
// i's two actions):
//   [obs (d) | action (d) | old logprob (H) | advantage (H) | return (H) | old value (H)]
// The one description of the row, for the buffer that packs it and both gradients that read
// it (ppo_gradient.h).
struct RowLayout {
  RowLayout(int n, int heads)
      : obs(0),
        action(2 * int64_t{n}),
        logprob(action + 2 * int64_t{n}),
        adv(logprob + heads),
        ret(adv + heads),
        value(ret + heads),
        width(value + heads) {}
  int64_t obs, action, logprob, adv, ret, value, width;
};

// Tensors [T steps, K environments, ...], allocated once and refilled every iteration.
struct RolloutBuffer {
  RolloutBuffer(int steps_per_env, int envs, int n, int heads);
  int64_t samples() const { return obs.size(0) * obs.size(1); }
  int heads() const { return static_cast<int>(values.size(2)); }
  // GAE per head (with per-agent rewards every agent has its own returns and advantages),
  // then every sample's row into `rows`.
  void pack_update_rows(double gamma, double gae_lambda);

  RowLayout layout;
  torch::Tensor obs, actions;               // [T, K, 2n]; actions as sampled (unclipped)
  torch::Tensor logprobs, values, rewards;  // [T, K, H]
  torch::Tensor dones;                      // [T, K], 1 where the step ended an episode
  torch::Tensor next_value;                 // [K, H], the bootstrap of the cut episodes
  torch::Tensor rows;                       // [T K, layout.width]
};

}  // namespace gridrl::rl
