// The optimizer step with each minibatch's gradient in parts (sharded_step.h) against PPO's own
// (ppo_gradient.h, ppo_update.h): the parts' gradient is the whole minibatch's to float rounding
// for every policy, loss option and head count, also with more parts than a short last
// minibatch has samples, and a step moves the parameters as PpoUpdate's does. That the numbers
// do not depend on the number of processes is tested with mpirun (distributed_training_test.cc).
#include "rl/sharded_step.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "common/error.h"
#include "rl/ppo.h"
#include "rl/ppo_minibatch.h"
#include "rl/ppo_update.h"

namespace gridrl::rl {
namespace {

using testing::every_loss_option;
using testing::expect_close;
using testing::random_rows;

// The networks, their optimizers and a minibatch, the same for the same seed.
struct Learner {
  Learner(PolicyKind kind, int n, int heads, const PpoOptions& o) {
    torch::manual_seed(5);
    actor = make_actor(kind, n, -0.3);
    critic = std::make_unique<Critic>(n, heads);
    actor_adam = std::make_unique<FlatAdam>(&actor->block(), o.actor_lr, o.adam_eps);
    critic_adam = std::make_unique<FlatAdam>(&critic->block(), o.critic_lr, o.adam_eps);
  }
  std::unique_ptr<Actor> actor;
  std::unique_ptr<Critic> critic;
  std::unique_ptr<FlatAdam> actor_adam, critic_adam;
};

void check_gradient(PolicyKind kind, PpoOptions o, int heads, int64_t batch, int shards,
                    const std::string& label) {
  SCOPED_TRACE(label);
  const int n = 4;
  Learner l(kind, n, heads, o);
  const torch::Tensor rows = random_rows(*l.actor, batch, heads);

  PpoGradient whole(n, heads);
  const MinibatchLosses ref = whole.compute(rows.data_ptr<float>(), batch, *l.actor, *l.critic, o);
  const torch::Tensor ref_grad =
      torch::cat({l.actor->block().flat_grad(), l.critic->block().flat_grad()});

  o.update_shards = shards;
  ShardedStep step(o, l.actor.get(), l.critic.get(), l.actor_adam.get(), l.critic_adam.get(),
                   single_process());
  const MinibatchLosses got = step.gradient(rows.data_ptr<float>(), batch);
  ASSERT_EQ(step.slice_begin(), 0);
  ASSERT_EQ(step.slice_end(), ref_grad.numel());
  const torch::Tensor grad =
      torch::from_blob(const_cast<float*>(step.slice_gradient()), {ref_grad.numel()});
  // The networks' float passes round differently on fewer rows.
  EXPECT_NEAR(got.policy_loss, ref.policy_loss, 1e-6);
  EXPECT_NEAR(got.value_loss, ref.value_loss, 1e-6);
  EXPECT_NEAR(got.approx_kl, ref.approx_kl, 1e-6);
  EXPECT_NEAR(got.clip_fraction, ref.clip_fraction, 1e-9);
  expect_close(grad, ref_grad, "the joint gradient");
  EXPECT_GT(ref_grad.abs().sum().item<double>(), 0.0);
}

TEST(ShardedStep, PartsSumToTheWholeMinibatchForEveryPolicy) {
  PpoOptions o;
  for (PolicyKind kind :
       {PolicyKind::kDecentralized, PolicyKind::kCentralized, PolicyKind::kDeadband}) {
    check_gradient(kind, o, 1, 16, 2, "2 parts, global reward");
    check_gradient(kind, o, 4, 16, 4, "4 parts, per-agent heads");
  }
}

TEST(ShardedStep, PartsSumToTheWholeWithEveryLossOption) {
  // The entropy bonus enters the log-std's gradient once (part 0), not once per part.
  PpoOptions o = every_loss_option();
  o.ent_coef = 0.05;
  check_gradient(PolicyKind::kDeadband, o, 1, 16, 3, "3 uneven parts, every option");
  check_gradient(PolicyKind::kDecentralized, o, 4, 16, 3, "3 uneven parts, per-agent heads");
}

TEST(ShardedStep, MorePartsThanAShortMinibatchHasSamples) {
  // The epoch's last minibatch may be shorter than the parts: the empty parts add nothing.
  PpoOptions o;
  o.ent_coef = 0.01;
  check_gradient(PolicyKind::kDeadband, o, 1, 2, 4, "a minibatch of 2 in 4 parts");
}

TEST(ShardedStep, AStepMovesTheParametersAsPpoUpdatesStep) {
  // One part: the same gradient; only the norm's summation order differs. A clip that binds.
  PpoOptions o;
  o.max_grad_norm = 0.05;
  for (PolicyKind kind : {PolicyKind::kDecentralized, PolicyKind::kDeadband}) {
    SCOPED_TRACE(kind == PolicyKind::kDeadband ? "deadband" : "decentralized");
    Learner a(kind, 4, 4, o), b(kind, 4, 4, o);
    const torch::Tensor rows = random_rows(*a.actor, 16, 4);
    const torch::Tensor before = b.critic->block().flat().clone();
    PpoUpdate update(o, a.actor.get(), a.critic.get());
    PpoOptions one_part = o;
    one_part.update_shards = 1;
    ShardedStep step(one_part, b.actor.get(), b.critic.get(), b.actor_adam.get(),
                     b.critic_adam.get(), single_process());
    for (int k = 0; k < 3; ++k) {
      update.minibatch_step(rows.data_ptr<float>(), 16, RowLayout(4, 4));
      step.step(rows.data_ptr<float>(), 16);
    }
    EXPECT_TRUE(torch::allclose(a.actor->block().flat(), b.actor->block().flat(), 0, 1e-7));
    EXPECT_TRUE(torch::allclose(a.critic->block().flat(), b.critic->block().flat(), 0, 1e-7));
    EXPECT_GT((b.critic->block().flat() - before).abs().max().item<double>(), 1e-4);
  }
}

// Rank 0 of `size` processes that never exchange anything (the constructor only asks the size).
class SizeOnly final : public Communicator {
 public:
  explicit SizeOnly(int size) : size_(size) {}
  int rank() const override { return 0; }
  int size() const override { return size_; }
  void allgather(const float*, size_t, float*) const override { ADD_FAILURE(); }
  void allgather(const double*, size_t, double*) const override { ADD_FAILURE(); }
  void allgather_in_place(float*, size_t) const override { ADD_FAILURE(); }
  void alltoall(const float*, size_t, float*) const override { ADD_FAILURE(); }

 private:
  int size_;
};

TEST(ShardedStep, PartsThatDoNotSplitOverTheProcessesAreAnError) {
  PpoOptions o;
  Learner l(PolicyKind::kDeadband, 3, 1, o);
  o.update_shards = 4;
  EXPECT_NO_THROW(ShardedStep(o, l.actor.get(), l.critic.get(), l.actor_adam.get(),
                              l.critic_adam.get(), SizeOnly(2)));
  o.update_shards = 3;
  try {
    ShardedStep(o, l.actor.get(), l.critic.get(), l.actor_adam.get(), l.critic_adam.get(),
                SizeOnly(2));
    ADD_FAILURE() << "3 parts over 2 processes were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--update-shards 3 must be a multiple of the 2 processes"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gridrl::rl
