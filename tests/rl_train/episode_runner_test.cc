// The episode runner against analytic episodes: a vehicle flying straight at a wall crashes where the
// crash clearance says, one hovering lasts to the time limit; every seed runs once whatever the batch,
// and the env's rendering switch is back as it was afterwards, also when the policy throws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "../collect/test_world.h"
#include "collect/vector_env.h"
#include "rl_train/episode_runner.h"

using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

constexpr float kWallX = 3.0f;
constexpr int64_t kMaxSteps = 100;

// The vehicle at the origin facing +x (no spawn noise), a wall across x = 3 m.
std::shared_ptr<const World> wall_ahead() {
  WorldSpec spec = default_spec("wall_ahead");
  spec.spawn.position = {0, 0, 2};
  spec.spawn.position_noise_m = 0;
  spec.spawn.yaw_noise_rad = 0;
  spec.vehicle.actuation_noise = 0;
  return world_of({wall_at(kWallX)}, spec);
}

// Odd seeds fly straight ahead at full speed, even seeds hover.
EnvBatchPolicy straight_or_hover(const VectorEnv& env) {
  return [&env](const uint8_t*, const std::vector<int>& envs, float* actions) {
    for (size_t k = 0; k < envs.size(); ++k) {
      const bool fly = env.state(envs[k]).episode_seed % 2 == 1;
      actions[2 * k] = fly ? 1.f : -1.f;
      actions[2 * k + 1] = 0.f;
    }
  };
}

std::vector<EpisodeOutcome> run(int instances, const std::vector<uint64_t>& seeds, std::vector<size_t>* done_order = nullptr) {
  VectorEnv env(wall_ahead(), instances, 1);
  EpisodeRunOptions opt;
  opt.max_steps = kMaxSteps;
  opt.observe = false;
  if (done_order) opt.on_done = [&](size_t i, const EpisodeOutcome&, EpisodeTrace&) { done_order->push_back(i); };
  return run_episodes(env, nullptr, seeds, opt, straight_or_hover(env));
}

}  // namespace

TEST(EpisodeRunner, FlyingAtAWallCrashesAtTheCrashClearanceAndHoveringReachesTheTimeLimit) {
  const std::vector<uint64_t> seeds = {1, 2, 3, 4, 5};
  std::vector<size_t> done_order;
  const std::vector<EpisodeOutcome> out = run(2, seeds, &done_order);
  ASSERT_EQ(out.size(), seeds.size());
  const WorldSpec spec = wall_ahead()->spec();
  const double per_step_m = spec.vehicle.max_linear_m_s * spec.vehicle.dt_s;
  const double to_crash_m = kWallX - spec.reward.crash_clearance_m;  // straight along +x from the origin
  for (size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_EQ(out[i].seed, seeds[i]);
    if (seeds[i] % 2 == 1) {
      EXPECT_TRUE(out[i].crashed) << i;
      EXPECT_FALSE(out[i].success) << i;
      EXPECT_EQ(out[i].steps, static_cast<int64_t>(std::ceil(to_crash_m / per_step_m))) << i;
      EXPECT_NEAR(out[i].path_length_m, to_crash_m, spec.vehicle.substep_m) << i;
      EXPECT_NEAR(out[i].min_clearance_m, spec.reward.crash_clearance_m, spec.vehicle.substep_m) << i;
    } else {
      EXPECT_FALSE(out[i].crashed) << i;
      EXPECT_TRUE(out[i].success) << i;
      EXPECT_EQ(out[i].steps, kMaxSteps) << i;
      EXPECT_NEAR(out[i].path_length_m, 0.0, 1e-9) << i;
      EXPECT_NEAR(out[i].min_clearance_m, kWallX, 1e-3) << i;
    }
  }
  // Each episode reported once, as it ends: the crashes (55 steps) before the hovering ones of their wave.
  ASSERT_EQ(done_order.size(), seeds.size());
  EXPECT_EQ(done_order.front(), 0u);
  std::vector<size_t> sorted = done_order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<size_t>{0, 1, 2, 3, 4}));
}

TEST(EpisodeRunner, AnEpisodeIsTheSameAloneAndInABatch) {
  const std::vector<uint64_t> seeds = {1, 2, 3, 4, 5, 6, 7};
  const std::vector<EpisodeOutcome> batched = run(3, seeds);
  for (size_t i = 0; i < seeds.size(); ++i) {
    const EpisodeOutcome alone = run(1, {seeds[i]}).at(0);
    EXPECT_EQ(alone.steps, batched[i].steps) << i;
    EXPECT_EQ(alone.crashed, batched[i].crashed) << i;
    EXPECT_EQ(alone.episode_return, batched[i].episode_return) << i;
    EXPECT_EQ(alone.path_length_m, batched[i].path_length_m) << i;
  }
}

TEST(EpisodeRunner, TheRenderingSwitchIsRestoredAlsoWhenThePolicyThrows) {
  VectorEnv env(wall_ahead(), 2, 1);
  EpisodeRunOptions opt;
  opt.max_steps = 5;
  opt.observe = false;
  env.set_rendering(false);
  run_episodes(env, nullptr, {1, 2}, opt, straight_or_hover(env));
  EXPECT_FALSE(env.rendering());
  env.set_rendering(true);
  run_episodes(env, nullptr, {1, 2}, opt, straight_or_hover(env));
  EXPECT_TRUE(env.rendering());  // off during the run (nothing observes), on again after it
  EXPECT_THROW(run_episodes(env, nullptr, {1, 2}, opt,
                            [](const uint8_t*, const std::vector<int>&, float*) { throw std::runtime_error("policy"); }),
               std::runtime_error);
  EXPECT_TRUE(env.rendering());
}
