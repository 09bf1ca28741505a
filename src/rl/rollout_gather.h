// A rollout split over the processes of a distributed run (docs/distributed.md), joined: every
// process steps its share of the environments, then every process gets the whole rollout in
// environment order, so all of them run the same update on the same numbers and their networks
// stay identical without ever being sent.
#pragma once

#include <vector>

#include "common/communicator.h"
#include "rl/networks.h"
#include "rl/rollout_buffer.h"
#include "rl/rollout_collector.h"

namespace gridrl::rl {

// The run's environments split into comm.size() equal shares; this process's. Throws Error
// when they do not divide.
EnvShare env_share(const Communicator& comm, int run_envs);

// `part` holds this process's share ([T, K / P, ...]); `whole` ([T, K, ...]) gets every
// share, process r's environments at [r K / P, (r + 1) K / P). Collective.
void gather_rollout(const Communicator& comm, const RolloutBuffer& part, RolloutBuffer* whole);
// Every share's environment stats, in environment order. Collective.
std::vector<EnvRolloutStats> gather_stats(const Communicator& comm,
                                          const std::vector<EnvRolloutStats>& part);
// Throws Error when the processes' networks differ (they run the same update on the same
// numbers, so they cannot unless their LibTorch builds or CPUs round differently). Collective.
void check_networks_agree(const Communicator& comm, const Actor& actor, const Critic& critic);

}  // namespace gridrl::rl
