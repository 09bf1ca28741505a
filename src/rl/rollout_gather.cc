#include "rl/rollout_gather.h"

#include <cstdint>
#include <cstring>
#include <string>

#include "common/error.h"

namespace gridrl::rl {
namespace {

// part [T, k, ...] of every process -> whole [T, P k, ...] (the environments are dimension 1;
// next_value [k, H] has them first: env_dim 0).
void gather_tensor(const Communicator& comm, const torch::Tensor& part, torch::Tensor* whole,
                   int64_t env_dim) {
  const torch::Tensor local = part.contiguous();
  std::vector<int64_t> shape = local.sizes().vec();
  shape.insert(shape.begin(), comm.size());
  torch::Tensor all = torch::empty(shape, local.options());
  comm.allgather(local.data_ptr<float>(), static_cast<size_t>(local.numel()),
                 all.data_ptr<float>());
  // [P, ..., k, ...] -> [..., P, k, ...] -> [..., P k, ...]
  whole->copy_(all.movedim(0, env_dim).reshape(whole->sizes()));
}

// FNV-1a over the bytes of a float tensor.
std::uint64_t fnv1a(const torch::Tensor& t, std::uint64_t h) {
  const torch::Tensor c = t.contiguous();
  const auto* bytes = static_cast<const unsigned char*>(c.data_ptr());
  const size_t n = static_cast<size_t>(c.numel()) * c.element_size();
  for (size_t i = 0; i < n; ++i) h = (h ^ bytes[i]) * 0x100000001B3ULL;
  return h;
}

}  // namespace

EnvShare env_share(const Communicator& comm, int run_envs) {
  const int p = comm.size();
  if (run_envs % p != 0) {
    throw Error("--num-envs " + std::to_string(run_envs) + " must be divisible by the " +
                std::to_string(p) + " processes of the run (each steps an equal share)");
  }
  const int count = run_envs / p;
  return {comm.rank() * count, count};
}

void gather_rollout(const Communicator& comm, const RolloutBuffer& part, RolloutBuffer* whole) {
  gather_tensor(comm, part.obs, &whole->obs, 1);
  gather_tensor(comm, part.actions, &whole->actions, 1);
  gather_tensor(comm, part.logprobs, &whole->logprobs, 1);
  gather_tensor(comm, part.values, &whole->values, 1);
  gather_tensor(comm, part.rewards, &whole->rewards, 1);
  gather_tensor(comm, part.dones, &whole->dones, 1);
  gather_tensor(comm, part.next_value, &whole->next_value, 0);
}

std::vector<EnvRolloutStats> gather_stats(const Communicator& comm,
                                          const std::vector<EnvRolloutStats>& part) {
  constexpr int w = EnvRolloutStats::kPackedSize;
  std::vector<double> local(part.size() * w), all(local.size() * comm.size());
  for (size_t k = 0; k < part.size(); ++k) part[k].pack(local.data() + k * w);
  comm.allgather(local.data(), local.size(), all.data());
  std::vector<EnvRolloutStats> stats;
  for (size_t k = 0; k < all.size() / w; ++k) stats.push_back(EnvRolloutStats::unpack(&all[k * w]));
  return stats;
}

void check_networks_agree(const Communicator& comm, const Actor& actor, const Critic& critic) {
  if (comm.size() == 1) return;
  const std::uint64_t h =
      fnv1a(critic.block().flat(), fnv1a(actor.block().flat(), 0xCBF29CE484222325ULL));
  // Two exact 32-bit halves (a double holds integers to 2^53).
  const double mine[2] = {static_cast<double>(h >> 32), static_cast<double>(h & 0xFFFFFFFFULL)};
  std::vector<double> all(2 * static_cast<size_t>(comm.size()));
  comm.allgather(mine, 2, all.data());
  for (int r = 1; r < comm.size(); ++r) {
    if (all[2 * r] != all[0] || all[2 * r + 1] != all[1]) {
      throw Error("the networks of process " + std::to_string(r) + " differ from process 0's " +
                  "after the same update: the processes round differently (different LibTorch " +
                  "builds or CPUs?); run every process on the same build and CPU type");
    }
  }
}

}  // namespace gridrl::rl
