// Depth network throughput at 160 x 128: one SC-SfMLearner training step (batch 4 snippets: 3 DispResNet
// passes, 4 PoseResNet passes, losses, backward, Adam; or one joint pass of each network,
// depth.joint_passes), where its time goes, and DepthModel inference at batch 1 and 32; each in fp32 and in
// bf16 (autocast; skipped where the CPU has no native bf16).
// Threads: all cores, or DCUPRL_THREADS.
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>

#include <chrono>

#include "core/rng.h"
#include "depth_train/depth_model.h"
#include "depth_train/depth_networks.h"
#include "depth_train/frozen_disp_net.h"
#include "depth_train/losses.h"
#include "depth_train/snippet_objective.h"
#include "tools/bench/bench_inputs.h"

using namespace dcuprl;

namespace {

void set_threads() { at::set_num_threads(bench_threads()); }

// bf16 where asked and the CPU has it; false (the benchmark skipped with a message) where it does not.
bool precision_available(benchmark::State& state, Precision precision) {
  if (precision == Precision::fp32 || cpu_has_bf16()) return true;
  state.SkipWithError("this CPU has no native bf16");
  return false;
}

void BM_TrainStep(benchmark::State& state) {
  set_threads();
  const int64_t B = state.range(0);
  const Precision precision = state.range(1) ? Precision::bf16 : Precision::fp32;
  if (!precision_available(state, precision)) return;
  TrainStepInputs in(B);
  for (auto _ : state) {
    SnippetLoss loss = snippet_objective(in.disp, in.pose, in.tgt, in.refs, in.K, LossWeights(), {}, 100.0, {}, {},
                                         NetworkPasses{precision, state.range(2) != 0});
    in.adam->zero_grad();
    loss.total.backward();
    in.adam->step();
  }
  state.SetLabel(std::string(precision_name(precision)) + (state.range(2) ? ", joint passes" : ", separate passes"));
  state.counters["snippets/s"] = benchmark::Counter(static_cast<double>(state.iterations() * B), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainStep)->ArgNames({"batch", "bf16", "joint"})->Args({4, 0, 0})->Args({4, 1, 0})->Args({4, 0, 1})->Args({4, 1, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(10);

// Where the training step's time goes (the same step as BM_TrainStep, in fp32 or bf16): the three
// DispResNet passes, the four PoseResNet passes, the losses (warps, SSIM, masks, smoothness), backward and
// Adam, each as milliseconds a step. The pieces are timed one after another, so they add up to the step.
void BM_TrainStepPhases(benchmark::State& state) {
  set_threads();
  const Precision precision = state.range(0) ? Precision::bf16 : Precision::fp32;
  if (!precision_available(state, precision)) return;
  TrainStepInputs in(4);
  DispResNet& disp = in.disp;
  PoseResNet& pose = in.pose;
  const torch::Tensor &tgt = in.tgt, &K = in.K;
  const std::vector<torch::Tensor>& refs = in.refs;
  double ms[5] = {0, 0, 0, 0, 0};
  using clock = std::chrono::steady_clock;
  auto lap = [](clock::time_point& t) {
    const clock::time_point now = clock::now();
    const double d = std::chrono::duration<double, std::milli>(now - t).count();
    t = now;
    return d;
  };
  auto depth_of = [&](const torch::Tensor& x) {
    std::vector<torch::Tensor> out;
    const AutocastGuard autocast(precision, false);
    for (const auto& d : disp->forward(x)) out.push_back(1.0 / d.to(torch::kFloat));
    return out;
  };
  auto pose_of = [&](const torch::Tensor& a, const torch::Tensor& b) {
    const AutocastGuard autocast(precision, false);
    return pose->forward(a, b).to(torch::kFloat);
  };
  for (auto _ : state) {
    clock::time_point t = clock::now();
    const std::vector<torch::Tensor> tgt_depths = depth_of(tgt);
    const std::vector<std::vector<torch::Tensor>> ref_depths = {depth_of(refs[0]), depth_of(refs[1])};
    ms[0] += lap(t);
    const std::vector<torch::Tensor> poses = {pose_of(tgt, refs[0]), pose_of(tgt, refs[1])};
    const std::vector<torch::Tensor> poses_inv = {pose_of(refs[0], tgt), pose_of(refs[1], tgt)};
    ms[1] += lap(t);
    const SnippetLoss loss = snippet_loss(tgt, refs, tgt_depths, ref_depths, poses, poses_inv, K, LossWeights());
    ms[2] += lap(t);
    in.adam->zero_grad();
    loss.total.backward();
    ms[3] += lap(t);
    in.adam->step();
    ms[4] += lap(t);
  }
  const double n = static_cast<double>(state.iterations());
  const char* names[] = {"disp_3_ms", "pose_4_ms", "losses_ms", "backward_ms", "adam_ms"};
  for (int k = 0; k < 5; ++k) state.counters[names[k]] = ms[k] / n;
  state.SetLabel(precision_name(precision));
}
BENCHMARK(BM_TrainStepPhases)->ArgNames({"bf16"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(10);

// Random pixels, as the reference's torch.rand in compare_reference.sh: a constant frame ran the same
// network 5-8 % faster here (335 against 360 ms a batch at fp32, one run after the other). bench_evaluate
// times it on rendered frames.
void time_predict(benchmark::State& state, const DepthModel& model, int64_t B, const std::string& label) {
  std::vector<uint8_t> rgb(static_cast<size_t>(B) * 160 * 128 * 3);
  Rng rng(1);
  for (auto& v : rgb) v = static_cast<uint8_t>(rng.uniform_int(256));
  std::vector<float> depth(static_cast<size_t>(B) * 160 * 128);
  for (auto _ : state) model.predict(rgb.data(), B, 160, 128, depth.data());
  state.SetLabel(label);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations() * B), benchmark::Counter::kIsRate);
}

void BM_Inference(benchmark::State& state) {
  set_threads();
  const int64_t B = state.range(0);
  const Precision precision = state.range(1) ? Precision::bf16 : Precision::fp32;
  if (!precision_available(state, precision)) return;
  auto model = DepthModel::load(untrained_depth_model("bench_depth_model.pt"), "cpu", static_cast<int>(B), precision);
  time_predict(state, *model, B, precision_name(precision));
}
BENCHMARK(BM_Inference)->ArgNames({"batch", "bf16"})->Args({1, 0})->Args({32, 0})->Args({1, 1})->Args({32, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5);

// The same through the frozen graph (depth.inference_graph: frozen; fp32 only): what compare_reference.sh
// sets beside the reference's eager DispResNet as well.
void BM_InferenceFrozen(benchmark::State& state) {
  set_threads();
  const int64_t B = state.range(0);
  auto model = DepthModel::load(untrained_depth_model("bench_depth_model.pt"), "cpu", static_cast<int>(B), Precision::fp32,
                                DepthGraph::frozen);
  time_predict(state, *model, B, "fp32 frozen");
}
BENCHMARK(BM_InferenceFrozen)->ArgNames({"batch"})->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5);

// The options DESIGN.md asks to measure side by side against the >= 100 frames/s target, on the bare
// network at batch 32: channels-last memory format (oneDNN's preferred layout), and a lower input
// resolution (128 x 96: what the same network costs on 0.6x the pixels), and the frozen graph
// (depth_train/frozen_disp_net.h: BatchNorm folded, oneDNN-prepacked weights). Arg: 0 plain, 1 channels-last,
// 2 plain at 128 x 96, 3 frozen; batch 32, or 1 at 96 x 64 (rl_train's observation) with the second arg.
void BM_InferenceOptions(benchmark::State& state) {
  set_threads();
  const int64_t option = state.range(0), single = state.range(1), B = single ? 1 : 32;
  const int64_t H = single ? 64 : option == 2 ? 96 : 128, W = single ? 96 : option == 2 ? 128 : 160;
  DispResNet disp(18, 1);
  disp->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor x = normalize_images(torch::rand({B, 3, H, W}));
  if (option == 3) {
    FrozenDispNet frozen(disp, FrozenDispNet::form_for_batch(B));
    for (auto _ : state) benchmark::DoNotOptimize(frozen.forward(x).data_ptr<float>());
  }
  if (option == 1) {
    for (auto& p : disp->parameters()) {
      if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
    }
    x = x.contiguous(torch::MemoryFormat::ChannelsLast);
  }
  if (option != 3) {
    for (auto _ : state) benchmark::DoNotOptimize(disp->forward(x)[0].data_ptr<float>());
  }
  const char* labels[] = {"NCHW", "channels-last", "NCHW", "frozen"};
  state.SetLabel(std::to_string(W) + "x" + std::to_string(H) + " " + labels[option]);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations() * B), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InferenceOptions)->ArgNames({"option", "batch1"})->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({3, 0})->Args({0, 1})->Args({3, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5);

// The frozen graph's two forms (frozen_disp_net.h) by batch size at quick's 96 x 64, on the bare network:
// where the channels-last graph overtakes the prepacked one sets FrozenDispNet::kLargeBatch.
// Args: graph 0 prepacked, 1 channels-last; the batch.
void BM_FrozenGraphs(benchmark::State& state) {
  set_threads();
  const int64_t channels_last = state.range(0), B = state.range(1);
  DispResNet disp(18, 1);
  disp->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = normalize_images(torch::rand({B, 3, 64, 96}));
  FrozenDispNet frozen(disp, channels_last ? FrozenForm::channels_last : FrozenForm::prepacked);
  for (auto _ : state) benchmark::DoNotOptimize(frozen.forward(x).data_ptr<float>());
  state.SetLabel(channels_last ? "channels-last" : "prepacked");
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations() * B), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FrozenGraphs)->ArgNames({"channels_last", "batch"})->ArgsProduct({{0, 1}, {1, 2, 4, 8, 16, 32}})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);

}  // namespace
