#include "collect/env.h"

#include <gtest/gtest.h>

#include <cmath>

#include "collect/vector_env.h"
#include "collect/world_spec.h"
#include "core/config.h"
#include "core/error.h"
#include "test_world.h"

using namespace dcuprl;
using namespace dcuprl::testing;

namespace {
std::shared_ptr<const World> open_field(double noise = 0.0) {
  WorldSpec spec = default_spec("open");
  spec.vehicle.actuation_noise = noise;
  spec.spawn.position = {0, 0, 2};
  return world_of({wall_at(1000.0f)}, spec);
}
}  // namespace

TEST(Kinematics, ActionMappingIsThePapers) {
  const VehicleSpec v;
  EXPECT_DOUBLE_EQ(velocity_from_action(-1, 0, v).forward_m_s, 0.0);
  EXPECT_DOUBLE_EQ(velocity_from_action(1, 1, v).forward_m_s, 0.22);
  EXPECT_DOUBLE_EQ(velocity_from_action(1, 1, v).yaw_rate_rad_s, 0.25);
  EXPECT_DOUBLE_EQ(velocity_from_action(0, -1, v).forward_m_s, 0.11);
  EXPECT_DOUBLE_EQ(velocity_from_action(0, -1, v).yaw_rate_rad_s, -0.25);
  EXPECT_DOUBLE_EQ(velocity_from_action(5, -5, v).forward_m_s, 0.22);  // clamped
}

TEST(Kinematics, ManyStepsMatchTheClosedFormCircle) {
  auto world = open_field();
  EnvState s;
  s.vehicle = {1.0, -2.0, 2.0, 0.4};
  s.clearance_m = 900;
  const double v = 0.22 * 0.75, w = 0.25 * 0.6;  // a0 = 0.5, a1 = 0.6
  const int steps = 700;
  for (int i = 0; i < steps; ++i) {
    step_env(*world, s, 0.5, 0.6);
  }
  const double t = steps * 0.2, th0 = 0.4;
  const double x = 1.0 + v / w * (std::sin(th0 + w * t) - std::sin(th0));
  const double y = -2.0 - v / w * (std::cos(th0 + w * t) - std::cos(th0));
  EXPECT_NEAR(s.vehicle.x, x, 1e-9);
  EXPECT_NEAR(s.vehicle.y, y, 1e-9);
  EXPECT_NEAR(s.vehicle.yaw, wrap_angle(th0 + w * t), 1e-9);
  EXPECT_NEAR(s.path_length_m, v * t, 1e-9);
}

TEST(Kinematics, StraightAndLateralMotionInTheBodyFrame) {
  const VehicleState s{0, 0, 2, M_PI / 2};  // facing +y
  VehicleState a = integrate(s, {1.0, 0, 0}, 2.0);
  EXPECT_NEAR(a.x, 0.0, 1e-12);
  EXPECT_NEAR(a.y, 2.0, 1e-12);
  VehicleState b = integrate(s, {0, 1.0, 0}, 2.0);  // left of +y is -x
  EXPECT_NEAR(b.x, -2.0, 1e-12);
  EXPECT_NEAR(b.y, 0.0, 1e-12);
}

TEST(Episode, TimeLimitEndsWithoutCrashAndRewardsEveryStep) {
  WorldSpec spec = default_spec("open");
  spec.max_steps = 25;
  spec.spawn.position = {0, 0, 2};
  auto world = world_of({wall_at(1000.0f)}, spec);
  EnvState s;
  reset_env(*world, s, 11);
  StepResult r;
  for (int i = 0; i < 25; ++i) r = step_env(*world, s, -1, 0);
  EXPECT_TRUE(r.time_limit);
  EXPECT_FALSE(r.crashed);
  EXPECT_NEAR(s.episode_return, 0.25, 1e-12);
  EXPECT_THROW(step_env(*world, s, 0, 0), std::exception);
}

TEST(Episode, SpawnNoiseIsSeededAndWithinTheDisc) {
  auto world = open_field();
  EnvState a, b, c;
  reset_env(*world, a, 5);
  reset_env(*world, b, 5);
  reset_env(*world, c, 6);
  EXPECT_EQ(a.vehicle.x, b.vehicle.x);
  EXPECT_EQ(a.vehicle.yaw, b.vehicle.yaw);
  EXPECT_NE(a.vehicle.x, c.vehicle.x);
  for (uint64_t seed = 0; seed < 100; ++seed) {
    reset_env(*world, a, seed);
    EXPECT_LE(std::hypot(a.vehicle.x, a.vehicle.y), 0.2 + 1e-12);
    EXPECT_LE(std::abs(a.vehicle.yaw), M_PI);
  }
}

TEST(VectorEnv, AnEpisodeIsTheSameAloneAndInABatch) {
  auto world = World::load("stage1");
  VectorEnv alone(world, 1, 1), batch(world, 4, 2);
  alone.reset({0}, {77});
  batch.reset({0, 1, 2, 3}, {5, 77, 9, 10});
  for (int t = 0; t < 30; ++t) {
    const float a0 = 0.3f * static_cast<float>(std::sin(t)), a1 = 0.8f * static_cast<float>(std::cos(0.3 * t));
    alone.step({a0, a1});
    batch.step({0.1f, 0.2f, a0, a1, -0.5f, 0.9f, 1.0f, -1.0f});
  }
  EXPECT_EQ(alone.state(0).vehicle.x, batch.state(1).vehicle.x);
  EXPECT_EQ(alone.state(0).vehicle.yaw, batch.state(1).vehicle.yaw);
  const size_t frame = 160 * 128 * 3;
  EXPECT_TRUE(std::equal(alone.rgb(0), alone.rgb(0) + frame, batch.rgb(1)));
}

TEST(Episode, SpeedRewardPaysTheAliveRewardInProportionToForwardSpeed) {
  WorldSpec spec = default_spec("open");
  spec.spawn.position = {0, 0, 2};
  spec.vehicle.actuation_noise = 0;
  spec.reward.kind = "speed";
  auto world = world_of({wall_at(1000.0f)}, spec);
  EnvState s;
  reset_env(*world, s, 3);
  EXPECT_DOUBLE_EQ(step_env(*world, s, -1, 0.7).reward, 0.0);         // hovering (turning in place) earns nothing
  EXPECT_DOUBLE_EQ(step_env(*world, s, 1, 0).reward, 0.01);           // full speed: the paper's alive reward
  EXPECT_DOUBLE_EQ(step_env(*world, s, 0, -0.3).reward, 0.005);       // half speed, half of it
}

TEST(Episode, SpeedRewardStopsGrowingAtTheTargetPace) {
  WorldSpec spec = default_spec("open");
  spec.spawn.position = {0, 0, 2};
  spec.vehicle.actuation_noise = 0;
  spec.reward.kind = "speed";
  spec.reward.speed_target_m_s = 0.11;  // half the maximum forward speed (0.22 m/s)
  auto world = world_of({wall_at(1000.0f)}, spec);
  EnvState s;
  reset_env(*world, s, 3);
  EXPECT_DOUBLE_EQ(step_env(*world, s, 1, 0).reward, 0.01);        // full speed: no more than the target earns
  EXPECT_DOUBLE_EQ(step_env(*world, s, 0, 0).reward, 0.01);        // half speed = the target: the full reward
  EXPECT_NEAR(step_env(*world, s, -0.5, 0).reward, 0.005, 1e-12);  // a quarter of the maximum, half the target
  EXPECT_DOUBLE_EQ(step_env(*world, s, -1, 0).reward, 0.0);        // hovering earns nothing
}

// reward.near_clearance_m / near_penalty: hovering 0.9 m from a wall (a band from 1.0 m down to the crash
// clearance 0.62 m) takes 0.05 x 0.1 / 0.38 off the alive reward 0.01; 0.044 m nearer (a full-speed period,
// 0.22 m/s x 0.2 s) 0.05 x 0.144 / 0.38; at 1.2 m nothing. Clearances are of float meshes: 1e-6.
TEST(Episode, NearPenaltyGrowsLinearlyFromTheBandToTheCrashClearance) {
  WorldSpec spec = default_spec("open");
  spec.spawn.position = {0, 0, 2};
  spec.spawn.min_clearance_m = 0.5;
  spec.spawn.position_noise_m = 0;
  spec.spawn.yaw_noise_rad = 0;
  spec.vehicle.actuation_noise = 0;
  spec.reward.near_clearance_m = 1.0;
  spec.reward.near_penalty = 0.05;
  auto near_wall = world_of({wall_at(0.9f)}, spec);
  EnvState s;
  reset_env(*near_wall, s, 3);
  EXPECT_NEAR(step_env(*near_wall, s, -1, 0).reward, 0.01 - 0.05 * 0.1 / 0.38, 1e-6);   // hovering at 0.9 m
  EXPECT_NEAR(step_env(*near_wall, s, 1, 0).reward, 0.01 - 0.05 * 0.144 / 0.38, 1e-6);  // then 0.856 m
  auto far_wall = world_of({wall_at(1.2f)}, spec);
  reset_env(*far_wall, s, 3);
  EXPECT_DOUBLE_EQ(step_env(*far_wall, s, -1, 0).reward, 0.01);
  // A band inside the crash clearance is refused, naming the key.
  const Config bad = Config::from_text("reward:\n  near_clearance_m: 0.5\n", "w.yaml");
  RewardSpec r;
  try {
    read_reward_spec(bad, "reward", r);
    FAIL() << "near_clearance_m inside the crash clearance accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reward.near_clearance_m"), std::string::npos) << e.what();
  }
}

TEST(VectorEnv, ActionRepeatHoldsTheActionAndSumsTheRewards) {
  auto world = open_field(0.05);
  VectorEnv once(world, 1, 1), held(world, 1, 1);
  held.set_action_repeat(4);
  once.reset({0}, {21});
  held.reset({0}, {21});
  double reward = 0;
  for (int t = 0; t < 4; ++t) {
    once.step({0.4f, -0.6f});
    reward += once.last_step(0).reward;
  }
  held.step({0.4f, -0.6f});
  EXPECT_EQ(held.state(0).step, 4);  // control periods, as the episode limit counts them
  EXPECT_EQ(held.state(0).vehicle.x, once.state(0).vehicle.x);
  EXPECT_EQ(held.state(0).vehicle.yaw, once.state(0).vehicle.yaw);
  EXPECT_NEAR(held.last_step(0).reward, reward, 1e-12);
  EXPECT_NEAR(reward, 0.04, 1e-12);
  const size_t frame = 160 * 128 * 3;
  EXPECT_TRUE(std::equal(held.rgb(0), held.rgb(0) + frame, once.rgb(0)));  // rendered after the last period
  EXPECT_THROW(held.set_action_repeat(0), InputError);
}

TEST(VectorEnv, ActionRepeatStopsAtTheTimeLimit) {
  WorldSpec spec = default_spec("open");
  spec.spawn.position = {0, 0, 2};
  spec.max_steps = 6;
  auto world = world_of({wall_at(1000.0f)}, spec);
  VectorEnv env(world, 1, 1);
  env.set_action_repeat(4);
  env.reset({0}, {1});
  env.step({1.0f, 0.0f});
  env.step({1.0f, 0.0f});  // 2 of its 4 periods left in the episode
  EXPECT_EQ(env.state(0).step, 6);
  EXPECT_TRUE(env.last_step(0).time_limit);
  EXPECT_NEAR(env.last_step(0).reward, 0.02, 1e-12);
}
