// evaluate's episode loop on 2 cores: agent steps/s of the vector env + observations + the agent's
// deterministic actor, per batch size (env instances = fixed network batch), for each input: predicted
// depth (DepthModel, untrained weights: the same cost), ground-truth depth, RGB, and the random baseline
// (no observations, no rendering). Episodes of at most 20 steps on stage1, 4 per env instance streamed as
// evaluate streams them; predicted depth also in bf16 (the depth network and the agent's trunk under
// autocast; skipped where the CPU has no native bf16). Threads: all cores, or DCUPRL_THREADS.
// Two rates: agent_steps/s over the whole run, and full_batch_steps/s over the stretches where every
// instance was live (no padding in the network's batch): the run's last episodes end one by one while the
// network still computes its fixed batch, a tail that 4 episodes an instance make about eight times what it
// is in a 1,000-episode evaluation. With predicted depth, DepthModel's own rate on the
// instances' rendered frames is timed before and after each run (outside the timed loop), so that
// full_batch_ratio (issue 14's target: 0.9x) compares rates of one process, seconds apart, on like frames.
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "collect/vector_env.h"
#include "collect/world.h"
#include "core/rng.h"
#include "core/sha256.h"
#include "depth_train/depth_model.h"
#include "evaluate/eval_policy.h"
#include "rl_train/agent.h"
#include "rl_train/observation_source.h"
#include "tools/bench/bench_inputs.h"

namespace fs = std::filesystem;
using namespace dcuprl;

namespace {

// An untrained agent folder as rl_train leaves it (checkpoint/ + state.json), and its depth model.
std::string make_agent(const std::string& method) {
  const fs::path dir = fs::temp_directory_path() / ("bench_evaluate_" + method);
  const fs::path model = untrained_depth_model("bench_evaluate_depth.pt");
  fs::remove_all(dir);
  AgentOptions opt;
  opt.in_channels = method == "curl_rgb" ? 9 : 3;
  Agent(opt, 1).save((dir / "checkpoint").string());
  AgentIdentity agent;
  agent.method = method;
  agent.world = "stage1";
  agent.depth_source = "model";
  agent.seed = 1;
  agent.max_episode_steps = 20;
  agent.obs_size = 100;
  agent.crop = 84;
  agent.config_json = "{}";
  agent.depth_model = model.string();
  agent.depth_model_sha256 = sha256_file(model.string());
  write_checkpoint_state((dir / "checkpoint").string(), dir.string(), agent, nlohmann::json{{"step", 0}});
  return dir.string();
}

// Arg 0: batch; Arg 1: 0 predicted depth, 1 ground-truth depth, 2 RGB, 3 random baseline; Arg 2: 1 = bf16;
// Arg 3: waves (2 = evaluate.overlap).
void BM_EvaluationSteps(benchmark::State& state) {
  at::set_num_threads(bench_threads());
  const int batch = static_cast<int>(state.range(0)), input = static_cast<int>(state.range(1));
  const Precision precision = state.range(2) ? Precision::bf16 : Precision::fp32;
  const int waves = static_cast<int>(state.range(3));  // 2: evaluate.overlap (2 x batch instances)
  if (precision == Precision::bf16 && !cpu_has_bf16()) {
    state.SkipWithError("this CPU has no native bf16");
    return;
  }
  std::unique_ptr<EvalPolicy> policy;
  std::string depth_model;
  if (input == 3) {
    policy = make_baseline_policy("random");
  } else {
    const AgentCheckpoint c = resolve_agent_checkpoint(make_agent(input == 2 ? "curl_rgb" : "depth_cuprl"), "last");
    policy = make_agent_policy(c, input == 1 ? "groundtruth" : "model", batch, "cpu", precision);
    depth_model = c.depth_model;
  }
  auto world = World::load("stage1");
  VectorEnv env(world, waves * batch, bench_threads());
  std::unique_ptr<ObservationSource> source;
  if (policy->observes()) source = std::make_unique<ObservationSource>(policy->frame_kind(), depth_model, 100, batch, "cpu", precision);
  EpisodeRunOptions opt;
  opt.max_steps = 20;
  opt.observe = policy->observes();
  opt.waves = waves;
  int64_t steps = 0, round = 0, full_steps = 0, model_frames = 0;
  double full_seconds = 0, model_seconds = 0;
  using Clock = std::chrono::steady_clock;
  const DepthModel* model = source ? source->model() : nullptr;
  const auto& cam = world->camera();
  const size_t pixels = static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height), frame_bytes = 3 * pixels;
  std::vector<uint8_t> frames(static_cast<size_t>(batch) * frame_bytes);
  std::vector<float> depth(static_cast<size_t>(batch) * pixels);
  auto time_model = [&] {  // three batches of the first instances' current frames, after one untimed
    state.PauseTiming();
    for (int i = 0; i < batch; ++i) std::memcpy(frames.data() + static_cast<size_t>(i) * frame_bytes, env.rgb(i), frame_bytes);
    model->predict(frames.data(), batch, cam.width, cam.height, depth.data());
    const Clock::time_point t0 = Clock::now();
    for (int k = 0; k < 3; ++k) model->predict(frames.data(), batch, cam.width, cam.height, depth.data());
    model_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    model_frames += 3 * batch;
    state.ResumeTiming();
  };
  if (model) {  // rendered frames for the first timing
    std::vector<int> all(static_cast<size_t>(env.size()));
    std::vector<uint64_t> seeds(all.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i), seeds[i] = derive_seed(9, "bench.frames", i);
    env.reset(all, seeds, opt.max_steps);
  }
  for (auto _ : state) {
    std::vector<uint64_t> seeds;
    // 4 episodes per instance: as in evaluate, a finished instance starts the next one.
    const int episodes = 4 * waves * batch;
    for (int i = 0; i < episodes; ++i) seeds.push_back(derive_seed(9, "bench", static_cast<uint64_t>(round * episodes + i)));
    ++round;
    if (model) time_model();
    // Between two policy calls one wave is stepped (the earlier call's instances) and one wave observed.
    Clock::time_point last_call;
    size_t last_live = 0;
    for (const auto& o : run_episodes(env, source.get(), seeds, opt, [&](const uint8_t* obs, const std::vector<int>& envs, float* a) {
           const Clock::time_point now = Clock::now();
           if (last_live == static_cast<size_t>(batch) && envs.size() == last_live) {
             full_steps += batch;
             full_seconds += std::chrono::duration<double>(now - last_call).count();
           }
           last_live = envs.size();
           last_call = now;
           policy->act(env, obs, envs, a);
         })) {
      steps += o.steps;
    }
    if (model) time_model();
  }
  state.counters["agent_steps/s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  const double full_rate = full_seconds > 0 ? static_cast<double>(full_steps) / full_seconds : 0.0;
  state.counters["full_batch_steps/s"] = full_rate;
  if (model && model_seconds > 0) {
    const double model_rate = static_cast<double>(model_frames) / model_seconds;
    state.counters["depth_model_frames/s"] = model_rate;
    state.counters["full_batch_ratio"] = full_rate / model_rate;
  }
}
BENCHMARK(BM_EvaluationSteps)
    ->ArgsProduct({{1, 8, 16, 32}, {0, 1, 2}, {0}, {1}})
    ->Args({32, 0, 1, 1})
    ->Args({32, 3, 0, 1})
    ->ArgsProduct({{16, 32}, {0}, {0, 1}, {2}})
    ->ArgNames({"batch", "input", "bf16", "waves"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(5);

}  // namespace
