// Simulator throughput on the shipped stage1 world: render only, clearance only, one env step, and the
// vector env on 2 threads (steps/s counts environment steps, each with a 160 x 128 RGB + depth frame).
#include <benchmark/benchmark.h>

#include <cmath>

#include "collect/env.h"
#include "collect/vector_env.h"
#include "collect/world.h"
#include "core/rng.h"

using namespace dcuprl;

namespace {

const std::shared_ptr<const World>& stage1() {
  static auto world = World::load("stage1");
  return world;
}

// Poses spread over the arena, away from obstacles, facing every direction.
std::vector<VehicleState> sample_poses(const World& world, int n) {
  std::vector<VehicleState> poses;
  Rng rng(7);
  while (static_cast<int>(poses.size()) < n) {
    VehicleState s{rng.uniform(-4, 4), rng.uniform(-4, 4), 2.0, rng.uniform(-M_PI, M_PI)};
    if (world.clearance({s.x, s.y, s.z}).clearance_m > 0.8) poses.push_back(s);
  }
  return poses;
}

void BM_Render(benchmark::State& state) {
  const World& world = *stage1();
  const auto poses = sample_poses(world, 64);
  std::vector<uint8_t> rgb(160 * 128 * 3);
  std::vector<float> depth(160 * 128);
  size_t i = 0;
  for (auto _ : state) {
    world.render(poses[i++ % poses.size()], rgb.data(), depth.data());
    benchmark::DoNotOptimize(rgb.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)->Unit(benchmark::kMicrosecond);

void BM_Clearance(benchmark::State& state) {
  const World& world = *stage1();
  const auto poses = sample_poses(world, 256);
  size_t i = 0;
  for (auto _ : state) {
    const VehicleState& s = poses[i++ % poses.size()];
    benchmark::DoNotOptimize(world.clearance({s.x, s.y, s.z}));
  }
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Clearance)->Unit(benchmark::kMicrosecond);

void BM_EnvStep(benchmark::State& state) {
  const World& world = *stage1();
  EnvState env;
  reset_env(world, env, 1);
  std::vector<uint8_t> rgb(160 * 128 * 3);
  std::vector<float> depth(160 * 128);
  Rng rng(3);
  uint64_t episode = 1;
  for (auto _ : state) {
    if (env.done()) reset_env(world, env, ++episode);
    step_env(world, env, rng.uniform(-1, 1), rng.uniform(-1, 1));
    world.render(env.vehicle, rgb.data(), depth.data());
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvStep)->Unit(benchmark::kMicrosecond);

void BM_VectorEnv(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  VectorEnv envs(stage1(), n, threads);
  std::vector<int> ids(static_cast<size_t>(n));
  std::vector<uint64_t> seeds(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ids[static_cast<size_t>(i)] = i, seeds[static_cast<size_t>(i)] = static_cast<uint64_t>(i);
  envs.reset(ids, seeds);
  std::vector<float> actions(static_cast<size_t>(2 * n));
  Rng rng(5);
  uint64_t next_seed = static_cast<uint64_t>(n);
  for (auto _ : state) {
    for (float& a : actions) a = static_cast<float>(rng.uniform(-1, 1));
    envs.step(actions);
    state.PauseTiming();
    for (int i = 0; i < n; ++i) {
      if (envs.state(i).done()) envs.reset({i}, {next_seed++});
    }
    state.ResumeTiming();
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VectorEnv)->Args({16, 1})->Args({16, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
