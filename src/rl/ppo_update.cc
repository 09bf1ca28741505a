#include "rl/ppo_update.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cstring>

#include "rl/ppo.h"

namespace gridrl::rl {
namespace {

// Mixed into the iteration seed so the shuffling stream differs from the action noise's.
constexpr std::uint64_t kShuffleSalt = 0x9E3779B97F4A7C15ULL;

// `batch` rows of the update buffer starting at `rows`, as a tensor sharing their storage.
torch::Tensor rows_view(const float* rows, int64_t batch, int64_t width) {
  return torch::from_blob(const_cast<float*>(rows), {batch, width}, torch::kFloat32);
}

}  // namespace

PpoUpdate::PpoUpdate(const PpoOptions& options, Actor* actor, Critic* critic,
                     const Communicator& comm)
    : options_(options),
      actor_(actor),
      critic_(critic),
      actor_adam_(std::make_unique<FlatAdam>(&actor->block(), options.actor_lr, options.adam_eps)),
      critic_adam_(
          std::make_unique<FlatAdam>(&critic->block(), options.critic_lr, options.adam_eps)),
      gradient_(actor->num_agents(), critic->heads()) {
  if (options.update_shards > 1) {
    sharded_ = std::make_unique<ShardedStep>(options, actor, critic, actor_adam_.get(),
                                             critic_adam_.get(), comm);
  }
}

MinibatchLosses PpoUpdate::minibatch_step(const float* rows, int64_t batch,
                                          const RowLayout& layout) {
  if (sharded_) return sharded_->step(rows, batch);
  const PpoOptions& o = options_;
  const MinibatchLosses l =
      o.autograd_update
          ? ppo_gradient_autograd(rows_view(rows, batch, layout.width), *actor_, *critic_, o)
          : gradient_.compute(rows, batch, *actor_, *critic_, o);
  const float clip = clip_scale(grad_norm({&actor_->block(), &critic_->block()}), o.max_grad_norm);
  actor_adam_->step(clip);
  actor_->project();
  critic_adam_->step(clip);
  return l;
}

int PpoUpdate::epoch(const float* rows, const int64_t* order, int64_t samples,
                     const RowLayout& layout, UpdateStats* sum) {
  const size_t row_bytes = sizeof(float) * static_cast<size_t>(layout.width);
  minibatch_rows_.resize(static_cast<size_t>(options_.minibatch_size * layout.width));
  int count = 0;
  for (int64_t start = 0; start < samples; start += options_.minibatch_size) {
    const int64_t size = std::min<int64_t>(options_.minibatch_size, samples - start);
    if (size < 2 && options_.norm_adv) continue;  // a 1-sample minibatch has no advantage spread
    for (int64_t b = 0; b < size; ++b) {
      std::memcpy(minibatch_rows_.data() + b * layout.width, rows + order[start + b] * layout.width,
                  row_bytes);
    }
    const MinibatchLosses l = minibatch_step(minibatch_rows_.data(), size, layout);
    sum->policy_loss += l.policy_loss;
    sum->value_loss += l.value_loss;
    sum->approx_kl += l.approx_kl;
    sum->clip_fraction += l.clip_fraction;
    ++count;
  }
  return count;
}

UpdateStats PpoUpdate::run(RolloutBuffer* buffer, std::uint64_t seed_iter) {
  buffer->pack_update_rows(options_.gamma, options_.gae_lambda);
  at::Generator shuffle = at::make_generator<at::CPUGeneratorImpl>(seed_iter ^ kShuffleSalt);
  const int64_t samples = buffer->samples();
  UpdateStats sum;
  int count = 0;
  for (int e = 0; e < options_.epochs; ++e) {
    torch::Tensor order;
    {
      torch::NoGradGuard no_grad;
      order = torch::randperm(samples, shuffle, torch::TensorOptions().dtype(torch::kLong));
    }
    count += epoch(buffer->rows.data_ptr<float>(), order.data_ptr<int64_t>(), samples,
                   buffer->layout, &sum);
  }
  if (sharded_) sharded_->share_optimizer_state();
  if (count > 0) {
    sum.policy_loss /= count;
    sum.value_loss /= count;
    sum.approx_kl /= count;
    sum.clip_fraction /= count;
  }
  torch::NoGradGuard no_grad;
  sum.entropy = gaussian_entropy(actor_->log_std()).item<double>();
  return sum;
}

}  // namespace gridrl::rl
