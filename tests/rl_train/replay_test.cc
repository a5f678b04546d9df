// The replay memory: stacks across episode boundaries, wrap-around, IS weights, uniform mode, save/load.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "rl_train/replay_buffer.h"
#include "rl_train/rl_trainer.h"
#include "core/config.h"
#include "core/error.h"

using namespace dcuprl;

namespace {
ReplayOptions tiny(int64_t capacity, bool prioritized) {
  ReplayOptions o;
  o.capacity = capacity;
  o.frame_channels = 1;
  o.frame_size = 2;  // 4 bytes a frame, each filled with the frame's id
  o.prioritized = prioritized;
  return o;
}
std::vector<uint8_t> frame(uint8_t id) { return std::vector<uint8_t>(4, id); }
// The frame ids of a stack (first byte of each frame).
std::vector<int> ids(const std::vector<uint8_t>& stack) { return {stack[0], stack[4], stack[8]}; }
void step(ReplayBuffer& r, uint8_t id, bool terminal = false, float reward = 0.01f) {
  const float a[2] = {0.5f, -0.5f};
  r.add_step(a, reward, terminal, frame(id).data());
}
}  // namespace

TEST(Replay, StacksRepeatTheResetFrameAndNeverCrossEpisodes) {
  ReplayBuffer r(tiny(64, true));
  r.start_episode(frame(10).data());  // episode A: 10, 11, 12, 13 (crash)
  step(r, 11);
  step(r, 12);
  step(r, 13, true, -1.f);
  r.start_episode(frame(20).data());  // episode B: 20, 21
  step(r, 21);
  std::vector<uint8_t> s(r.stack_bytes());
  r.stack_at(0, s.data());
  EXPECT_EQ(ids(s), (std::vector<int>{10, 10, 10}));  // the reference's reset: the first frame three times
  r.stack_at(1, s.data());
  EXPECT_EQ(ids(s), (std::vector<int>{10, 10, 11}));
  r.stack_at(3, s.data());
  EXPECT_EQ(ids(s), (std::vector<int>{11, 12, 13}));
  r.stack_at(4, s.data());
  EXPECT_EQ(ids(s), (std::vector<int>{20, 20, 20}));  // not 12, 13, 20
  r.stack_at(5, s.data());
  EXPECT_EQ(ids(s), (std::vector<int>{20, 20, 21}));
  r.latest_stack(s.data());
  EXPECT_EQ(ids(s), (std::vector<int>{20, 20, 21}));
  EXPECT_EQ(r.transitions(), 4);  // 3 in A, 1 in B; episode starts are not transitions

  // Every sampled transition pairs obs (ending at k - 1) with next_obs (ending at k) of one episode.
  Rng rng(1);
  for (int k = 0; k < 20; ++k) {
    const ReplayBatch b = r.sample(4, rng);
    for (int64_t i = 0; i < b.size; ++i) {
      const int last_obs = b.obs[static_cast<size_t>(i) * 12 + 8], last_next = b.next_obs[static_cast<size_t>(i) * 12 + 8];
      EXPECT_EQ(last_next, last_obs + 1);
      EXPECT_EQ(b.not_done[static_cast<size_t>(i)], last_next == 13 ? 0.f : 1.f);  // only the crash is terminal
      EXPECT_EQ(b.reward[static_cast<size_t>(i)], last_next == 13 ? -1.f : 0.01f);
    }
  }
}

TEST(Replay, WrapAroundDropsTransitionsWhoseFramesAreGone) {
  ReplayBuffer r(tiny(8, true));
  r.start_episode(frame(0).data());
  for (uint8_t i = 1; i < 20; ++i) step(r, i);  // 20 slots through a ring of 8
  // Slots 12..19 are in the ring; transition k needs frames k-3 .. k: k = 15..19 remain.
  EXPECT_EQ(r.transitions(), 5);
  Rng rng(2);
  for (int k = 0; k < 50; ++k) {
    const ReplayBatch b = r.sample(3, rng);
    for (int64_t i = 0; i < b.size; ++i) {
      const uint8_t* o = &b.obs[static_cast<size_t>(i) * 12];
      EXPECT_GE(o[0], 12);  // never a stale frame from an overwritten slot
      EXPECT_EQ(o[4], o[0] + 1);
      EXPECT_EQ(o[8], o[4] + 1);
    }
  }
}

TEST(Replay, ImportanceWeightsFollowTheFormula) {
  // Three transitions with priorities 1, 2, 4 (alpha 1 so the tree holds them as given), beta 0.5:
  // P = 1/7, 2/7, 4/7; w = (N P)^-beta / max w with N = 3.
  ReplayOptions o = tiny(16, true);
  o.alpha = 1.0;
  o.beta_start = o.beta_end = 0.5;
  o.epsilon = 1e-9;
  ReplayBuffer r(o);
  r.start_episode(frame(0).data());
  step(r, 1);
  step(r, 2);
  step(r, 3);
  r.update_priorities({1, 2, 3}, {1.0 - 1e-9, 2.0 - 1e-9, 4.0 - 1e-9});
  Rng rng(5);
  const ReplayBatch b = r.sample(64, rng);
  const double w_max = std::pow(3.0 * 1 / 7, -0.5);
  for (int64_t i = 0; i < b.size; ++i) {
    const double p = (b.slot[static_cast<size_t>(i)] == 1 ? 1.0 : b.slot[static_cast<size_t>(i)] == 2 ? 2.0 : 4.0) / 7.0;
    EXPECT_NEAR(b.weight[static_cast<size_t>(i)], std::pow(3.0 * p, -0.5) / w_max, 1e-6);
  }
  EXPECT_DOUBLE_EQ(r.max_priority(), 4.0);
  step(r, 4);  // new transitions enter at the current maximum priority
  EXPECT_EQ(r.transitions(), 4);
}

TEST(Replay, BetaAnnealsAndUniformModeHasUnitWeights) {
  ReplayOptions o = tiny(16, false);
  o.beta_samplings = 10;
  ReplayBuffer r(o);
  r.start_episode(frame(0).data());
  step(r, 1);
  step(r, 2);
  r.update_priorities({1}, {100.0});  // ignored without PER
  Rng rng(9);
  EXPECT_DOUBLE_EQ(r.beta(), 0.4);
  for (int k = 0; k < 5; ++k) {
    const ReplayBatch b = r.sample(8, rng);
    for (float w : b.weight) EXPECT_EQ(w, 1.f);
  }
  EXPECT_NEAR(r.beta(), 0.7, 1e-12);
  for (int k = 0; k < 10; ++k) r.sample(1, rng);
  EXPECT_DOUBLE_EQ(r.beta(), 1.0);
}

TEST(Replay, BetaAnnealsOverTheRunsUpdatesUnlessTheConfigFixesIt) {
  // quick's 600 steps, 300 of them random, one update a step: beta reaches 1 at the 300th sampling.
  RlSettings s = read_rl_settings(Config::from_text("rl: {steps: 600, init_random_steps: 300}\n", "q.yaml"), "depth_cuprl");
  EXPECT_EQ(replay_options_for_run(s).beta_samplings, 300);
  s.updates_per_step = 2;
  EXPECT_EQ(replay_options_for_run(s).beta_samplings, 600);
  s.steps = 1200;  // --steps overrides after the config is read
  EXPECT_EQ(replay_options_for_run(s).beta_samplings, 1800);
  const RlSettings fixed = read_rl_settings(Config::from_text("rl: {per: {beta_samplings: 100000}}\n", "p.yaml"), "depth_cuprl");
  EXPECT_EQ(replay_options_for_run(fixed).beta_samplings, 100000);
  RlSettings negative = fixed;
  negative.replay.beta_samplings = -1;
  EXPECT_THROW(replay_options_for_run(negative), InputError);
}

TEST(Replay, SaveAndLoadRestoreEverything) {
  const std::string path = std::string(DCUPRL_TEST_TMP) + "/replay_roundtrip.h5";
  std::filesystem::create_directories(DCUPRL_TEST_TMP);
  ReplayBuffer a(tiny(8, true));
  a.start_episode(frame(0).data());
  for (uint8_t i = 1; i < 11; ++i) step(a, i, false, i * 0.1f);
  a.update_priorities({3, 4}, {0.5, 3.0});
  a.save(path);
  ReplayBuffer b(tiny(8, true));
  b.load(path);
  EXPECT_EQ(b.written(), a.written());
  EXPECT_EQ(b.transitions(), a.transitions());
  EXPECT_DOUBLE_EQ(b.max_priority(), a.max_priority());
  Rng ra(4), rb(4);
  const ReplayBatch x = a.sample(6, ra), y = b.sample(6, rb);
  EXPECT_EQ(x.slot, y.slot);
  EXPECT_EQ(x.obs, y.obs);
  EXPECT_EQ(x.weight, y.weight);
  EXPECT_EQ(x.reward, y.reward);
  ReplayBuffer other(tiny(16, true));
  EXPECT_THROW(other.load(path), std::exception);  // capacity differs: named in the message
}

TEST(Replay, OneHundredThousandDepthTransitionsFitIn1_2GB) {
  ReplayOptions o;  // 1 x 100 x 100 depth frames
  o.capacity = 100000;
  EXPECT_LE(ReplayBuffer::bytes_for(o), size_t{1200} * 1000 * 1000);
  EXPECT_GE(ReplayBuffer::bytes_for(o), size_t{100000} * 100 * 100);  // every frame stored once, not 3 x
  ReplayOptions small = tiny(1000, true);
  EXPECT_EQ(ReplayBuffer(small).allocated_bytes(), ReplayBuffer::bytes_for(small));
}

// n-step returns by hand: discount 0.5, three steps. Episode A: rewards 1, 2, 4, 8 then a crash (-16);
// episode B ends at the time limit after rewards 1, 3 (the next episode's start is not part of it).
TEST(Replay, NStepReturnsSumAnEpisodesRewardsAndStopAtItsEnd) {
  ReplayOptions o = tiny(64, false);
  o.n_step = 3;
  o.discount = 0.5;
  ReplayBuffer r(o);
  r.start_episode(frame(10).data());
  step(r, 11, false, 1.f);
  step(r, 12, false, 2.f);
  step(r, 13, false, 4.f);
  step(r, 14, false, 8.f);
  step(r, 15, true, -16.f);
  r.start_episode(frame(20).data());
  step(r, 21, false, 1.f);
  step(r, 22, false, 3.f);
  r.start_episode(frame(30).data());
  // By the frame its obs stack ends at: the return, the last frame of next_obs, the bootstrap weight.
  struct Expected {
    float reward;
    int next_frame;
    float not_done;
  };
  const std::map<int, Expected> expected = {
      {10, {1 + 0.5f * 2 + 0.25f * 4, 13, 0.25f}},   // three rewards, bootstrap discount^2 beside the agent's
      {11, {2 + 0.5f * 4 + 0.25f * 8, 14, 0.25f}},
      {12, {4 + 0.5f * 8 + 0.25f * -16, 15, 0.f}},   // reaches the crash: no bootstrap
      {13, {8 + 0.5f * -16, 15, 0.f}},               // the crash is the second step
      {14, {-16, 15, 0.f}},
      {20, {1 + 0.5f * 3, 22, 0.5f}},                // the time limit after two steps: bootstrap discount^1
      {21, {3, 22, 1.f}},
  };
  Rng rng(3);
  std::set<int> seen;
  for (int k = 0; k < 40; ++k) {
    const ReplayBatch b = r.sample(7, rng);
    for (int64_t i = 0; i < b.size; ++i) {
      const size_t n = static_cast<size_t>(i);
      const int obs_frame = b.obs[n * 12 + 8];
      const Expected& e = expected.at(obs_frame);
      EXPECT_FLOAT_EQ(b.reward[n], e.reward) << "from frame " << obs_frame;
      EXPECT_EQ(b.next_obs[n * 12 + 8], e.next_frame) << "from frame " << obs_frame;
      EXPECT_FLOAT_EQ(b.not_done[n], e.not_done) << "from frame " << obs_frame;
      seen.insert(obs_frame);
    }
  }
  EXPECT_EQ(seen.size(), expected.size());
}
