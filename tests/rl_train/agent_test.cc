// One agent update end to end on tiny tensors: finite losses, every piece run, the policy changed; the
// same in bf16: deterministic per seed and close to fp32.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "depth_train/precision.h"
#include "../cli_runner.h"
#include "rl_train/agent.h"
#include "rl_train/networks.h"

using namespace dcuprl;

namespace {

AgentOptions tiny_options(Precision precision = Precision::fp32) {
  AgentOptions o;
  o.in_channels = 3;
  o.obs_size = 24;
  o.crop = 20;
  o.hidden = 32;
  o.actor_update_every = 1;
  o.precision = precision;
  return o;
}

ReplayBatch tiny_batch(Rng& rng) {
  ReplayBatch b;
  b.size = 4;
  b.obs.resize(4 * 3 * 24 * 24);
  for (auto& v : b.obs) v = static_cast<uint8_t>(rng.uniform_int(256));
  b.next_obs = b.obs;
  b.action = {0.1f, -0.2f, 0.9f, 0.3f, -1.f, 1.f, 0.f, 0.f};
  b.reward = {0.01f, 0.01f, -1.f, 0.01f};
  b.not_done = {1.f, 1.f, 0.f, 1.f};
  b.weight = {1.f, 0.5f, 1.f, 0.25f};
  return b;
}

// From seed 1 on the tiny batch: the deterministic actions before any update, the critic losses of
// three updates and the actions after them.
struct UpdateTrace {
  std::vector<float> actions_before, actions_after;
  std::vector<double> critic_losses;
  bool operator==(const UpdateTrace& o) const {
    return actions_before == o.actions_before && actions_after == o.actions_after && critic_losses == o.critic_losses;
  }
};

UpdateTrace three_updates(const AgentOptions& options, int first_step = 0) {
  Agent agent(options, 1);
  Rng rng(2);
  const ReplayBatch b = tiny_batch(rng);
  UpdateTrace t;
  t.actions_before.resize(8);
  t.actions_after.resize(8);
  agent.act(b.obs.data(), 4, true, t.actions_before.data());
  torch::manual_seed(0);
  for (int step = first_step; step < first_step + 3; ++step) t.critic_losses.push_back(agent.update(b, step, rng).critic_loss);
  agent.act(b.obs.data(), 4, true, t.actions_after.data());
  return t;
}

}  // namespace

TEST(Agent, UpdatesChangeTheNetworksAndActionsStayInRange) {
  Agent agent(tiny_options(), 1);
  Rng rng(2);
  const ReplayBatch b = tiny_batch(rng);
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

TEST(Agent, WithLayerNormInTheCriticUpdatesToFiniteLosses) {
  AgentOptions o = tiny_options();
  o.critic_layernorm = true;
  Agent agent(o, 1);
  Rng rng(2);
  const ReplayBatch b = tiny_batch(rng);
  for (int step = 0; step < 3; ++step) {
    const UpdateStats s = agent.update(b, step, rng);
    EXPECT_TRUE(std::isfinite(s.critic_loss) && std::isfinite(s.actor_loss) && std::isfinite(s.curl_loss));
  }
}

// rl.reset_every: the update at a reset step is the same as without resets, then the actor's MLP and the
// twin Q MLPs are drawn anew (the target's the same fresh values) while the trunk and the encoder heads
// keep what they learned; the same seed resets the same way.
TEST(Agent, AResetDrawsTheHeadsAnewAndKeepsTheTrunk) {
  AgentOptions with_resets = tiny_options();
  with_resets.reset_every = 3;
  const auto trained = [](const AgentOptions& o, const std::string& name) {
    Agent agent(o, 1);
    Rng rng(2);
    const ReplayBatch b = tiny_batch(rng);
    for (int step = 1; step <= 3; ++step) {
      torch::manual_seed(step);  // as the trainer seeds each update
      agent.update(b, step, rng);
    }
    const std::string dir = dcuprl::testing::fresh_dir(name);
    agent.save(dir);
    NetworkShape shape;
    shape.in_channels = o.in_channels, shape.crop = o.crop, shape.feature_dim = o.feature_dim, shape.hidden = o.hidden;
    Critic critic(ConvTrunk(o.in_channels, o.crop), shape), target(ConvTrunk(o.in_channels, o.crop), shape);
    Actor actor(ConvTrunk(o.in_channels, o.crop), shape);
    torch::load(critic, dir + "/critic.pt");
    torch::load(target, dir + "/critic_target.pt");
    torch::load(actor, dir + "/actor.pt");
    return std::make_tuple(critic, target, actor);
  };
  const auto [critic, target, actor] = trained(with_resets, "agent_reset");
  const auto [critic_kept, target_kept, actor_kept] = trained(tiny_options(), "agent_no_reset");
  const auto [critic_again, target_again, actor_again] = trained(with_resets, "agent_reset_again");
  const auto same = [](const torch::nn::Module& a, const torch::nn::Module& b) {
    const auto pa = a.parameters(), pb = b.parameters();
    for (size_t i = 0; i < pa.size(); ++i) {
      if (!torch::equal(pa[i], pb[i])) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(*critic->encoder, *critic_kept->encoder)) << "the trunk or the critic's encoder head was reset";
  EXPECT_TRUE(same(*actor->encoder->fc, *actor_kept->encoder->fc)) << "the actor's encoder head was reset";
  EXPECT_FALSE(same(*critic->q1, *critic_kept->q1)) << "Q1 not reset";
  EXPECT_FALSE(same(*critic->q2, *critic_kept->q2)) << "Q2 not reset";
  EXPECT_FALSE(same(*actor->mlp, *actor_kept->mlp)) << "the actor's MLP not reset";
  EXPECT_TRUE(same(*critic->q1, *target->q1) && same(*critic->q2, *target->q2)) << "the target Q not the fresh Q";
  EXPECT_TRUE(same(*critic->q1, *critic_again->q1) && same(*actor->mlp, *actor_again->mlp)) << "not deterministic";
}

// rl.lr_final_fraction: past lr_decay_updates every rate is the fraction of its base, so the updates are
// bit for bit those of an agent configured with the scaled rates (halving a double is exact); at fraction 0
// nothing learns any more.
TEST(Agent, DecayedLearningRatesEndAtTheirFraction) {
  AgentOptions decayed = tiny_options(), halved = tiny_options(), frozen = tiny_options();
  decayed.lr_final_fraction = 0.5;
  decayed.lr_decay_updates = 1;  // updates 1, 2, 3 are past it
  for (double* lr : {&halved.actor_lr, &halved.critic_lr, &halved.encoder_lr, &halved.alpha_lr}) *lr *= 0.5;
  frozen.lr_final_fraction = 0;
  frozen.lr_decay_updates = 1;
  const UpdateTrace with_decay = three_updates(decayed, 1);
  EXPECT_TRUE(with_decay == three_updates(halved, 1)) << "the decayed rates are not the halved ones";
  EXPECT_NE(with_decay.actions_after, three_updates(tiny_options(), 1).actions_after) << "the decay changed nothing";
  const UpdateTrace without_learning = three_updates(frozen, 1);
  EXPECT_EQ(without_learning.actions_after, without_learning.actions_before) << "rates of 0 still moved the policy";
}

// bf16 (the conv trunks under autocast) repeats itself bit for bit, and the same weights act and judge
// nearly as in fp32: the actions before any update and the first update's critic loss (its targets and
// Q values come from the untouched networks): measured 0.0023 at most and 0.08 % (2026-12-18, AMD EPYC with
// AVX512_BF16), bounds 0.01 and 2 %. Later updates amplify the difference (Adam's normalised steps), so
// they are compared for determinism only.
TEST(Agent, Bf16UpdatesAreDeterministicAndNearFp32) {
  if (!cpu_has_bf16()) GTEST_SKIP() << "this CPU has no native bf16";
  const UpdateTrace fp32 = three_updates(tiny_options(Precision::fp32));
  const UpdateTrace bf16 = three_updates(tiny_options(Precision::bf16));
  EXPECT_TRUE(three_updates(tiny_options(Precision::bf16)) == bf16) << "same seed, same bits";
  EXPECT_NE(fp32.actions_before, bf16.actions_before) << "bf16 ran as fp32";
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(bf16.actions_before[i], fp32.actions_before[i], 0.01) << "action component " << i;
  EXPECT_NEAR(bf16.critic_losses[0], fp32.critic_losses[0], 0.02 * std::abs(fp32.critic_losses[0])) << "first critic loss";
  double largest = 0;
  for (size_t i = 0; i < 8; ++i) {
    largest = std::max(largest, std::abs(static_cast<double>(bf16.actions_before[i]) - fp32.actions_before[i]));
  }
  std::printf("bf16 vs fp32: largest action difference %.5f, first critic loss %.6f vs %.6f\n", largest, bf16.critic_losses[0],
              fp32.critic_losses[0]);
}

// rl.policy_average_tau: the average starts as the live actor and takes that fraction of the way to it
// after every update; it acts only when acting is deterministic, and it does not change the training.
// At 1 it is the live actor after each update (x * 0 + y * 1 is y), so those runs are the plain ones bit for
// bit; at 0.5 the evaluations' actions move less far than the live actor's; it survives save and load.
TEST(Agent, ThePolicyAverageActsDeterministicallyAndFollowsTheLiveActor) {
  const UpdateTrace plain = three_updates(tiny_options());
  AgentOptions full = tiny_options(), half = tiny_options();
  full.policy_average_tau = 1;
  half.policy_average_tau = 0.5;
  EXPECT_TRUE(three_updates(full) == plain) << "an average at tau 1 is not the live actor";
  const UpdateTrace averaged = three_updates(half);
  EXPECT_EQ(averaged.actions_before, plain.actions_before) << "the average does not start as the live actor";
  EXPECT_EQ(averaged.critic_losses, plain.critic_losses) << "the average changed the training";
  EXPECT_NE(averaged.actions_after, plain.actions_after) << "the live actor acted, not the average";
  double moved_plain = 0, moved_average = 0;
  for (size_t i = 0; i < 8; ++i) {
    moved_plain += std::abs(plain.actions_after[i] - plain.actions_before[i]);
    moved_average += std::abs(averaged.actions_after[i] - averaged.actions_before[i]);
  }
  EXPECT_GT(moved_average, 0) << "the average did not move";
  EXPECT_LT(moved_average, moved_plain) << "the average moved as far as the live actor";

  Agent trained(half, 1), loaded(half, 9);
  Rng rng(2);
  const ReplayBatch b = tiny_batch(rng);
  torch::manual_seed(0);
  for (int step = 0; step < 3; ++step) trained.update(b, step, rng);
  const std::string dir = std::string(DCUPRL_TEST_TMP) + "/agent_policy_average";
  trained.save(dir);
  loaded.load(dir);
  std::vector<float> a_trained(8), a_loaded(8);
  trained.act(b.obs.data(), 4, true, a_trained.data());
  loaded.act(b.obs.data(), 4, true, a_loaded.data());
  EXPECT_EQ(a_loaded, a_trained) << "the loaded average acts differently";
}
