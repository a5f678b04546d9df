// The agent's costs on 2 cores: one full CURL-SAC update (critic + actor + temperature + targets + CURL +
// PER sampling and priority updates) at batch 128, 3 x 84 x 84 from 100 x 100 stacks; the same without
// CURL (sac_cnn_prio); the replay bookkeeping alone (sample + priorities), to show it is a small share;
// and the acting loop's env steps/s with DepthModel inference at batch 1 (render + depth + observation +
// actor). The update also in bf16 (the conv trunks under autocast; skipped where the CPU has no native
// bf16). Threads: all cores, or DCUPRL_THREADS.
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>

#include "collect/vector_env.h"
#include "collect/world.h"
#include "rl_train/agent.h"
#include "rl_train/observation_source.h"
#include "rl_train/replay_buffer.h"
#include "tools/bench/bench_inputs.h"

using namespace dcuprl;

namespace {

// A replay of 10,000 random 100 x 100 depth frames in 10 episodes.
ReplayBuffer filled_replay(bool prioritized) {
  ReplayOptions o;
  o.capacity = 10000;
  o.prioritized = prioritized;
  ReplayBuffer r(o);
  Rng rng(1);
  std::vector<uint8_t> frame(r.frame_bytes());
  const float a[2] = {0.1f, 0.2f};
  for (int e = 0; e < 10; ++e) {
    for (auto& v : frame) v = static_cast<uint8_t>(rng.uniform_int(256));
    r.start_episode(frame.data());
    for (int t = 0; t < 999; ++t) {
      frame[static_cast<size_t>(t)] = static_cast<uint8_t>(t);
      r.add_step(a, 0.01f, false, frame.data());
    }
  }
  return r;
}

void BM_AgentUpdate(benchmark::State& state) {
  at::set_num_threads(bench_threads());
  const bool curl = state.range(0) != 0;
  const Precision precision = state.range(1) ? Precision::bf16 : Precision::fp32;
  if (precision == Precision::bf16 && !cpu_has_bf16()) {
    state.SkipWithError("this CPU has no native bf16");
    return;
  }
  ReplayBuffer replay = filled_replay(true);
  AgentOptions o;
  o.curl = curl;
  o.precision = precision;
  Agent agent(o, 1);
  Rng rng(2);
  int64_t step = 0;
  for (auto _ : state) {
    const ReplayBatch batch = replay.sample(128, rng);
    const UpdateStats s = agent.update(batch, step++, rng);
    replay.update_priorities(batch.slot, s.mean_abs_td);
  }
  state.SetLabel(std::string(curl ? "depth_cuprl (CURL + PER)" : "sac_cnn_prio (PER, no CURL)") + " " + precision_name(precision));
  state.counters["updates/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AgentUpdate)->ArgNames({"curl", "bf16"})->Args({1, 0})->Args({0, 0})->Args({1, 1})->Args({0, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(10);

void BM_ReplayBookkeeping(benchmark::State& state) {
  ReplayBuffer replay = filled_replay(true);
  Rng rng(3);
  std::vector<double> td(128, 0.5);
  for (auto _ : state) {
    const ReplayBatch batch = replay.sample(128, rng);
    replay.update_priorities(batch.slot, td);
    benchmark::DoNotOptimize(batch.obs.data());
  }
  state.counters["batches/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayBookkeeping)->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(2);

void BM_ActingStep(benchmark::State& state) {
  const int n = bench_threads();
  at::set_num_threads(n);
  const std::string path = untrained_depth_model("bench_agent_depth_model.pt");
  auto world = World::load("stage1");
  VectorEnv env(world, 1, n);
  ObservationSource source(FrameKind::predicted_depth, path, 100, 1, "cpu");
  Agent agent(AgentOptions(), 1);
  ReplayOptions ro;
  ro.capacity = 2000;
  ReplayBuffer replay(ro);
  std::vector<uint8_t> frame(source.frame_bytes()), obs(replay.stack_bytes());
  uint64_t episode = 0;
  bool open = false;
  for (auto _ : state) {
    if (!open) {
      env.reset({0}, {episode++});
      source.observe(env, {0}, frame.data());
      replay.start_episode(frame.data());
      open = true;
    }
    float a[2];
    replay.latest_stack(obs.data());
    agent.act(obs.data(), 1, false, a);
    env.step({a[0], a[1]});
    source.observe(env, {0}, frame.data());
    replay.add_step(a, static_cast<float>(env.last_step(0).reward), env.state(0).crashed, frame.data());
    open = !env.state(0).done();
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ActingStep)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5);

}  // namespace
