// The update's rows: every field where RowLayout says, for one and for per-agent heads.
#include "rl/rollout_buffer.h"

#include <gtest/gtest.h>

#include "rl/ppo.h"

namespace gridrl::rl {
namespace {

void check_rows(int n, int heads) {
  SCOPED_TRACE(heads);
  const int steps = 3, envs = 2, d = 2 * n;
  torch::manual_seed(3);
  RolloutBuffer b(steps, envs, n, heads);
  for (torch::Tensor* t : {&b.obs, &b.actions, &b.logprobs, &b.values, &b.rewards}) {
    t->copy_(torch::randn(t->sizes()));
  }
  b.dones[1][0] = 1.0f;
  b.next_value.copy_(torch::randn(b.next_value.sizes()));
  b.pack_update_rows(0.9, 0.8);
  const Gae gae = compute_gae(b.rewards, b.values, b.dones.unsqueeze(2), b.next_value, 0.9, 0.8);
  const RowLayout& at = b.layout;
  ASSERT_EQ(b.rows.sizes(), (std::vector<int64_t>{steps * envs, at.width}));
  EXPECT_EQ(at.width, 2 * d + 4 * heads);
  const auto by_sample = [&](const torch::Tensor& t) { return t.reshape({steps * envs, -1}); };
  EXPECT_TRUE(b.rows.narrow(1, at.obs, d).equal(by_sample(b.obs)));
  EXPECT_TRUE(b.rows.narrow(1, at.action, d).equal(by_sample(b.actions)));
  EXPECT_TRUE(b.rows.narrow(1, at.logprob, heads).equal(by_sample(b.logprobs)));
  EXPECT_TRUE(b.rows.narrow(1, at.adv, heads).equal(by_sample(gae.advantages)));
  EXPECT_TRUE(b.rows.narrow(1, at.ret, heads).equal(by_sample(gae.returns)));
  EXPECT_TRUE(b.rows.narrow(1, at.value, heads).equal(by_sample(b.values)));
}

TEST(RolloutBuffer, PacksEveryFieldWhereRowLayoutSays) {
  check_rows(3, 1);
  check_rows(3, 3);
}

}  // namespace
}  // namespace gridrl::rl
