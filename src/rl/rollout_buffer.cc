#include "rl/rollout_buffer.h"

#include "rl/ppo.h"

namespace gridrl::rl {

RolloutBuffer::RolloutBuffer(int steps_per_env, int envs, int n, int heads) : layout(n, heads) {
  const int64_t t = steps_per_env, k = envs, d = 2 * int64_t{n}, h = heads;
  obs = torch::zeros({t, k, d});
  actions = torch::zeros({t, k, d});
  logprobs = torch::zeros({t, k, h});
  values = torch::zeros({t, k, h});
  rewards = torch::zeros({t, k, h});
  dones = torch::zeros({t, k});
  next_value = torch::zeros({k, h});
  rows = torch::zeros({t * k, layout.width});
}

void RolloutBuffer::pack_update_rows(double gamma, double gae_lambda) {
  torch::NoGradGuard no_grad;
  const int64_t d = obs.size(2), h = heads(), count = samples();
  const Gae gae = compute_gae(rewards, values, dones.unsqueeze(2), next_value, gamma, gae_lambda);
  rows.narrow(1, layout.obs, d).copy_(obs.view({count, d}));
  rows.narrow(1, layout.action, d).copy_(actions.view({count, d}));
  rows.narrow(1, layout.logprob, h).copy_(logprobs.view({count, h}));
  rows.narrow(1, layout.adv, h).copy_(gae.advantages.view({count, h}));
  rows.narrow(1, layout.ret, h).copy_(gae.returns.view({count, h}));
  rows.narrow(1, layout.value, h).copy_(values.view({count, h}));
}

}  // namespace gridrl::rl
