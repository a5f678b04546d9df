// One agent update end to end on tiny tensors: finite losses, every piece run, the policy changed.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "core/rng.h"
#include "rl_train/agent.h"

using namespace dcuprl;

TEST(Agent, UpdatesChangeTheNetworksAndActionsStayInRange) {
  AgentOptions o;
  o.in_channels = 3;
  o.obs_size = 24;
  o.crop = 20;
  o.hidden = 32;
  o.actor_update_every = 1;
  Agent agent(o, 1);
  ReplayBatch b;
  b.size = 4;
  Rng rng(2);
  b.obs.resize(4 * 3 * 24 * 24);
  for (auto& v : b.obs) v = static_cast<uint8_t>(rng.uniform_int(256));
  b.next_obs = b.obs;
  b.action = {0.1f, -0.2f, 0.9f, 0.3f, -1.f, 1.f, 0.f, 0.f};
  b.reward = {0.01f, 0.01f, -1.f, 0.01f};
  b.not_done = {1.f, 1.f, 0.f, 1.f};
  b.weight = {1.f, 0.5f, 1.f, 0.25f};
  std::vector<float> before(8), after(8);
  agent.act(b.obs.data(), 4, true, before.data());
  for (float a : before) {
    EXPECT_GE(a, -1.f);
    EXPECT_LE(a, 1.f);
  }
  torch::manual_seed(0);
  for (int step = 0; step < 3; ++step) {
    const UpdateStats s = agent.update(b, step, rng);
    EXPECT_TRUE(std::isfinite(s.critic_loss) && std::isfinite(s.actor_loss) && std::isfinite(s.curl_loss));
    EXPECT_TRUE(s.actor_updated && s.curl_updated);
    ASSERT_EQ(s.mean_abs_td.size(), 4u);
  }
  agent.act(b.obs.data(), 4, true, after.data());
  EXPECT_NE(before, after);
}
