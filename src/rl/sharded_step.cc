#include "rl/sharded_step.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace gridrl::rl {
namespace {

// The joint vector's blocks: slices are whole blocks, so each block's sum of squares is the same
// arithmetic whatever the number of processes. 16 kB: a slice boundary within a block of L1.
constexpr int64_t kBlock = 4096;
constexpr int kLosses = 4;  // MinibatchLosses' fields, packed in this order

void pack(const MinibatchLosses& l, double* out) {
  out[0] = l.policy_loss;
  out[1] = l.value_loss;
  out[2] = l.approx_kl;
  out[3] = l.clip_fraction;
}

void add(const double* in, MinibatchLosses* l) {
  l->policy_loss += in[0];
  l->value_loss += in[1];
  l->approx_kl += in[2];
  l->clip_fraction += in[3];
}

int64_t ceil_div(int64_t a, int64_t b) { return (a + b - 1) / b; }

}  // namespace

ShardedStep::ShardedStep(const PpoOptions& options, Actor* actor, Critic* critic,
                         FlatAdam* actor_adam, FlatAdam* critic_adam, const Communicator& comm)
    : options_(options),
      actor_(actor),
      critic_(critic),
      actor_adam_(actor_adam),
      critic_adam_(critic_adam),
      comm_(comm),
      gradient_(actor->num_agents(), critic->heads()) {
  const int shards = options.update_shards, processes = comm.size();
  if (shards % processes != 0) {
    throw Error("--update-shards " + std::to_string(shards) + " must be a multiple of the " +
                std::to_string(processes) +
                " processes of the run (each computes an equal share of every minibatch's "
                "gradient)");
  }
  mine_ = shards / processes;
  actor_size_ = actor->block().numel();
  joint_size_ = actor_size_ + critic->block().numel();
  const int64_t blocks_per_slice = ceil_div(ceil_div(joint_size_, kBlock), processes);
  slice_size_ = blocks_per_slice * kBlock;
  slice_begin_ = std::min(comm.rank() * slice_size_, joint_size_);  // within all_slices_ too
  slice_end_ = std::min(slice_begin_ + slice_size_, joint_size_);
  send_.resize(static_cast<size_t>(processes * mine_ * slice_size_));
  received_.resize(static_cast<size_t>(shards * slice_size_));
  slice_grad_.resize(static_cast<size_t>(slice_size_));
  all_slices_.resize(static_cast<size_t>(processes * slice_size_));
  block_squares_.resize(static_cast<size_t>(blocks_per_slice));
  all_block_squares_.resize(static_cast<size_t>(processes * blocks_per_slice));
  losses_mine_.resize(static_cast<size_t>(mine_ * kLosses));
  losses_all_.resize(static_cast<size_t>(shards * kLosses));
}

void ShardedStep::read_joint(const float* actor, const float* critic, int64_t begin, int64_t end,
                             float* out) const {
  const int64_t actor_end = std::min(end, actor_size_), critic_begin = std::max(begin, actor_size_);
  if (begin < actor_end) out = std::copy(actor + begin, actor + actor_end, out);
  if (critic_begin < end) {
    std::copy(critic + (critic_begin - actor_size_), critic + (end - actor_size_), out);
  }
}

void ShardedStep::write_joint(const float* in, int64_t begin, int64_t end, float* actor,
                              float* critic) const {
  const int64_t actor_end = std::min(end, actor_size_), critic_begin = std::max(begin, actor_size_);
  if (begin < actor_end) {
    std::copy(in, in + (actor_end - begin), actor + begin);
    in += actor_end - begin;
  }
  if (critic_begin < end)
    std::copy(in, in + (end - critic_begin), critic + (critic_begin - actor_size_));
}

MinibatchLosses ShardedStep::gradient(const float* rows, int64_t batch) {
  const int processes = comm_.size(), shards = options_.update_shards;
  const int first = comm_.rank() * mine_;
  for (int k = 0; k < mine_; ++k) {
    const MinibatchLosses l =
        gradient_.compute(rows, batch, *actor_, *critic_, options_, {first + k, shards});
    pack(l, &losses_mine_[static_cast<size_t>(k * kLosses)]);
    const float* ga = actor_->block().flat_grad().data_ptr<float>();
    const float* gc = critic_->block().flat_grad().data_ptr<float>();
    for (int q = 0; q < processes; ++q) {  // block q of the alltoall: slice q of each part
      const int64_t begin = std::min(q * slice_size_, joint_size_);
      const int64_t end = std::min(begin + slice_size_, joint_size_);
      float* out = &send_[static_cast<size_t>((q * mine_ + k) * slice_size_)];
      read_joint(ga, gc, begin, end, out);
      std::fill(out + (end - begin), out + slice_size_, 0.0f);
    }
  }
  // received_: part s's gradient on this slice at [s slice_size_, (s + 1) slice_size_).
  comm_.alltoall(send_.data(), static_cast<size_t>(mine_ * slice_size_), received_.data());
  sum_parts();
  comm_.allgather(losses_mine_.data(), losses_mine_.size(), losses_all_.data());
  MinibatchLosses sum;
  for (int s = 0; s < shards; ++s) add(&losses_all_[static_cast<size_t>(s * kLosses)], &sum);
  return sum;
}

// Block by block (a block stays in L1 between the sum and its squares): the parts summed in
// order, ((part 0 + part 1) + part 2) + ..., then the block's sum of squares (padding adds 0).
void ShardedStep::sum_parts() {
  const int shards = options_.update_shards;
  for (size_t j = 0; j < block_squares_.size(); ++j) {
    float* out = &slice_grad_[j * kBlock];
    const float* part0 = &received_[j * kBlock];
    if (shards == 1) {
      std::copy(part0, part0 + kBlock, out);
    } else {
      const float* part1 = part0 + slice_size_;
      for (int64_t i = 0; i < kBlock; ++i) out[i] = part0[i] + part1[i];
    }
    for (int s = 2; s < shards; ++s) {
      const float* part = part0 + s * slice_size_;
      for (int64_t i = 0; i < kBlock; ++i) out[i] += part[i];
    }
    block_squares_[j] = sum_of_squares(out, kBlock);
  }
}

double ShardedStep::joint_norm() {
  comm_.allgather(block_squares_.data(), block_squares_.size(), all_block_squares_.data());
  double sum = 0;
  for (double s : all_block_squares_) sum += s;
  return std::sqrt(sum);
}

void ShardedStep::adam_on_slice(float clip) {
  actor_adam_->count_step();
  critic_adam_->count_step();
  const int64_t actor_end = std::min(slice_end_, actor_size_);
  if (slice_begin_ < actor_end) {
    actor_adam_->update(slice_grad_.data(), slice_begin_, actor_end, clip);
  }
  const int64_t critic_begin = std::max(slice_begin_, actor_size_);
  if (critic_begin < slice_end_) {
    critic_adam_->update(slice_grad_.data() + (critic_begin - slice_begin_),
                         critic_begin - actor_size_, slice_end_ - actor_size_, clip);
  }
}

void ShardedStep::share_joint(float* actor, float* critic) {
  // all_slices_ is the joint vector (padded): slice q at [q slice_size_, (q + 1) slice_size_).
  read_joint(actor, critic, slice_begin_, slice_end_, all_slices_.data() + slice_begin_);
  comm_.allgather_in_place(all_slices_.data(), static_cast<size_t>(slice_size_));
  write_joint(all_slices_.data(), 0, slice_begin_, actor, critic);
  write_joint(all_slices_.data() + slice_end_, slice_end_, joint_size_, actor, critic);
}

MinibatchLosses ShardedStep::step(const float* rows, int64_t batch) {
  const MinibatchLosses losses = gradient(rows, batch);
  adam_on_slice(clip_scale(joint_norm(), options_.max_grad_norm));
  share_joint(actor_->block().flat().data_ptr<float>(), critic_->block().flat().data_ptr<float>());
  actor_->project();
  return losses;
}

void ShardedStep::share_optimizer_state() {
  share_joint(actor_adam_->exp_avg().data_ptr<float>(), critic_adam_->exp_avg().data_ptr<float>());
  share_joint(actor_adam_->exp_avg_sq().data_ptr<float>(),
              critic_adam_->exp_avg_sq().data_ptr<float>());
}

}  // namespace gridrl::rl
