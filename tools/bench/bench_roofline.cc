// How close each hot path runs to what this CPU can do. It measures the CPU's own rates (a 2048^2 matrix
// product; a 3 x 3 convolution 64->64 on 32 x 64 x 80, NCHW and channels-last) per precision, counts the
// MACs of each hot path's convolutions and matrix products from the networks' shapes (depth_train/
// work_counter.h), times the path, and prints achieved GFLOP/s (2 x MACs / time) against those rates:
// DepthModel inference at batch 1 and 32, the depth training step at batch 4, each at 160 x 128 (the
// project's) and 96 x 64 (quick's network input); the agent update at batch 128 at the paper's sizes (100 /
// 84 px, hidden 1024) and quick's (32 / 28 px, hidden 256). bf16 rows only where the device has bf16.
// --device cuda runs all of it on the GPU (tools/gpu/run.sh builds it there with LibTorch and header-only
// libraries alone: no core/cli, no replay buffer).
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/machine_info.h"
#include "core/rng.h"
#include "core/threads.h"
#include "depth_train/depth_model.h"
#include "depth_train/precision.h"
#include "depth_train/snippet_objective.h"
#include "depth_train/torch_device.h"
#include "depth_train/work_counter.h"
#include "rl_train/agent.h"
#include "tools/bench/bench_inputs.h"

using namespace dcuprl;

namespace {

using Call = std::function<void()>;

torch::Device device = torch::kCPU;

void synchronize() {
  if (device.is_cuda()) torch::cuda::synchronize();
}

// Milliseconds a call, after two warm-up calls, over at least `seconds` and 3 calls; a GPU's queue drained
// before the clock starts and after each call.
double time_ms(const Call& call, double seconds) {
  using clock = std::chrono::steady_clock;
  call();
  call();
  synchronize();
  const clock::time_point start = clock::now();
  int64_t calls = 0;
  double elapsed = 0;
  do {
    call();
    synchronize();
    ++calls;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (calls < 3 || elapsed < seconds);
  return 1e3 * elapsed / static_cast<double>(calls);
}

WorkCount work_of(const Call& call) {
  WorkCounter counter;
  call();
  return counter.count();
}

struct Limits {
  double matmul = 0, conv = 0, conv_nchw = 0, conv_channels_last = 0;  // GFLOP/s
};

Limits measure_limits(Precision p, double seconds) {
  torch::manual_seed(0);
  const torch::TensorOptions type = torch::TensorOptions().device(device).dtype(p == Precision::bf16 ? torch::kBFloat16 : torch::kFloat);
  Limits l;
  const torch::Tensor a = torch::rand({2048, 2048}, type), b = torch::rand({2048, 2048}, type);
  l.matmul = 2.0 * 2048.0 * 2048.0 * 2048.0 / (1e6 * time_ms([&] { torch::mm(a, b); }, seconds));
  const torch::Tensor x = torch::rand({32, 64, 64, 80}, type), w = torch::rand({64, 64, 3, 3}, type);
  const double conv_flops = 2.0 * 32 * 64 * 64 * 80 * 64 * 9;
  l.conv_nchw = conv_flops / (1e6 * time_ms([&] { torch::conv2d(x, w, {}, 1, 1); }, seconds));
  const torch::Tensor xl = x.contiguous(torch::MemoryFormat::ChannelsLast), wl = w.contiguous(torch::MemoryFormat::ChannelsLast);
  l.conv_channels_last = conv_flops / (1e6 * time_ms([&] { torch::conv2d(xl, wl, {}, 1, 1); }, seconds));
  l.conv = std::max(l.conv_nchw, l.conv_channels_last);
  return l;
}

struct PathResult {
  std::string path, size;
  Precision precision = Precision::fp32;
  WorkCount work;
  double ms = 0;
  double gflops() const { return 2.0 * work.macs() / (1e6 * ms); }
};

PathResult measure(const std::string& path, const std::string& size, Precision p, const Call& call, double seconds) {
  PathResult r{path, size, p, work_of(call), 0};
  r.ms = time_ms(call, seconds);
  std::fprintf(stderr, "roofline: %s, %s, %s: %.1f ms, %.2f GMAC, %.0f GFLOP/s\n", path.c_str(), size.c_str(),
               precision_name(p), r.ms, r.work.macs() / 1e9, r.gflops());
  return r;
}

void depth_inference(std::vector<PathResult>& out, Precision p, int width, int height, const std::string& size, double seconds) {
  const std::string file = untrained_depth_model("roofline_depth_model.pt", width, height);
  for (int64_t batch : {1, 32}) {
    auto model = DepthModel::load(file, device.str(), static_cast<int>(batch), p);
    std::vector<uint8_t> rgb(static_cast<size_t>(batch) * 160 * 128 * 3);  // camera frames, resized inside
    Rng rng(1);
    for (auto& v : rgb) v = static_cast<uint8_t>(rng.uniform_int(256));
    std::vector<float> depth(static_cast<size_t>(batch) * 160 * 128);
    out.push_back(measure("depth inference, batch " + std::to_string(batch), size, p,
                          [&] { model->predict(rgb.data(), batch, 160, 128, depth.data()); }, seconds));
  }
}

void depth_step(std::vector<PathResult>& out, Precision p, int width, int height, const std::string& size, double seconds) {
  TrainStepInputs in(4, width, height, device);
  out.push_back(measure("depth training step, batch 4", size, p, [&] {
    SnippetLoss loss = snippet_objective(in.disp, in.pose, in.tgt, in.refs, in.K, LossWeights(), {}, 100.0, {}, {},
                                         NetworkPasses{p, false});
    in.adam->zero_grad();
    loss.total.backward();
    in.adam->step();
  }, seconds));
}

void agent_update(std::vector<PathResult>& out, Precision p, int obs, int crop, int hidden, const std::string& size,
                  double seconds) {
  const ReplayBatch batch = random_replay_batch(128, obs);
  AgentOptions o;
  o.obs_size = obs;
  o.crop = crop;
  o.hidden = hidden;
  o.precision = p;
  o.device = device.str();
  Agent agent(o, 1);
  Rng rng(2);
  int64_t step = 0;
  out.push_back(measure("agent update (CURL), batch 128", size, p, [&] { agent.update(batch, step++, rng); }, seconds));
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string percent(double part, double whole) { return fixed(100.0 * part / whole, 0) + " %"; }

using LimitsByPrecision = std::map<Precision, Limits>;

std::string limits_table(const LimitsByPrecision& limits, const std::string& here) {
  const int n = at::get_num_threads();
  std::string t = "| " + here + ", " + std::to_string(n) + (n == 1 ? " thread" : " threads") +
                  " | matrix product 2048² | 3x3 conv 64→64, 32 x 64 x 80 NCHW | channels-last |\n|---|---:|---:|---:|\n";
  for (const auto& [p, l] : limits) {
    t += "| " + std::string(precision_name(p)) + " GFLOP/s | " + fixed(l.matmul, 0) + " | " + fixed(l.conv_nchw, 0) + " | " +
         fixed(l.conv_channels_last, 0) + " |\n";
  }
  return t;
}

std::string paths_table(const std::vector<PathResult>& results, const LimitsByPrecision& limits) {
  std::string t = "| hot path | size | precision | GMAC a call (conv + matmul) | ms a call | GFLOP/s | of the matrix product | "
                  "of the convolution |\n|---|---|---|---:|---:|---:|---:|---:|\n";
  for (const PathResult& r : results) {
    const Limits& l = limits.at(r.precision);
    t += "| " + r.path + " | " + r.size + " | " + precision_name(r.precision) + " | " + fixed(r.work.macs() / 1e9, 2) + " (" +
         fixed(r.work.convolution_macs / 1e9, 2) + " + " + fixed(r.work.matmul_macs / 1e9, 2) + ") | " + fixed(r.ms, 1) +
         " | " + fixed(r.gflops(), 0) + " | " + percent(r.gflops(), l.matmul) + " | " + percent(r.gflops(), l.conv) + " |\n";
  }
  return t;
}

// The fp32 paths' `count` layers with the most MACs (bf16 runs the same layers).
std::string layer_tables(const std::vector<PathResult>& results, int count) {
  std::string t;
  for (const PathResult& r : results) {
    if (count == 0 || r.precision != Precision::fp32) continue;
    t += "\n" + r.path + ", " + r.size + ": the " + std::to_string(count) + " layers with the most MACs\n\n"
         "| layer | calls | GMAC | share |\n|---|---:|---:|---:|\n";
    for (size_t k = 0; k < r.work.layers.size() && static_cast<int>(k) < count; ++k) {
      const LayerWork& w = r.work.layers[k];
      t += "| " + w.layer + " | " + std::to_string(w.calls) + " | " + fixed(w.macs / 1e9, 3) + " | " +
           percent(w.macs, r.work.macs()) + " |\n";
    }
  }
  return t;
}

nlohmann::json results_json(const std::vector<PathResult>& results, const LimitsByPrecision& limits) {
  nlohmann::json json = {{"format", "dcuprl.roofline"}, {"version", 1}, {"threads", at::get_num_threads()},
                         {"limits", nlohmann::json::array()}, {"paths", nlohmann::json::array()}};
  for (const auto& [p, l] : limits) {
    json["limits"].push_back({{"precision", precision_name(p)}, {"matmul_gflops", l.matmul}, {"conv_nchw_gflops", l.conv_nchw},
                              {"conv_channels_last_gflops", l.conv_channels_last}});
  }
  for (const PathResult& r : results) {
    nlohmann::json layer_list = nlohmann::json::array();
    for (const LayerWork& w : r.work.layers) layer_list.push_back({{"layer", w.layer}, {"calls", w.calls}, {"macs", w.macs}});
    json["paths"].push_back({{"path", r.path}, {"size", r.size}, {"precision", precision_name(r.precision)},
                             {"convolution_macs", r.work.convolution_macs}, {"matmul_macs", r.work.matmul_macs},
                             {"ms", r.ms}, {"gflops", r.gflops()}, {"layers", layer_list}});
  }
  return json;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"How close each hot path (depth inference, the depth training step, the agent update) runs to this "
               "CPU's own matrix-product and convolution rates, per precision: MACs counted from the networks' "
               "shapes, achieved GFLOP/s against the measured limits"};
  double seconds = 3;
  int threads = 0, layers = 0;
  std::string out_dir, device_name = "cpu", machine_label;
  app.add_option("--seconds", seconds, "time each measurement at least this long")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--layers", layers, "also list each path's N layers with the most MACs")->check(CLI::NonNegativeNumber);
  app.add_option("--device", device_name, "cpu or cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  app.add_option("--machine", machine_label, "the machine as the table's header names it (default: the CPU's model)");
  app.add_option("--out", out_dir, "also write DIR/table.md (with revision, machine, date, command) and DIR/results.json");
  try {  // core/cli.h's run_cli would pull in HDF5, which the GPU build has not: the same exit statuses here
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  try {
    set_thread_budget(threads);
    at::set_num_threads(thread_budget());
    device = torch_device(device_name);
    std::vector<Precision> precisions = {Precision::fp32};
    if (resolve_precision(Precision::bf16, device_name) == Precision::bf16) precisions.push_back(Precision::bf16);

    std::map<Precision, Limits> limits;
    std::vector<PathResult> results;
    for (Precision p : precisions) {
      const Limits& l = limits[p] = measure_limits(p, seconds);
      std::fprintf(stderr, "roofline: %s limits: matrix product %.0f, convolution %.0f GFLOP/s\n", precision_name(p),
                   l.matmul, l.conv);
      depth_inference(results, p, 160, 128, "160 x 128", seconds);
      depth_inference(results, p, 96, 64, "96 x 64 (quick)", seconds);
      depth_step(results, p, 160, 128, "160 x 128", seconds);
      depth_step(results, p, 96, 64, "96 x 64 (quick)", seconds);
      agent_update(results, p, 100, 84, 1024, "100 / 84 px, hidden 1024 (paper)", seconds);
      agent_update(results, p, 32, 28, 256, "32 / 28 px, hidden 256 (quick)", seconds);
    }

    const std::string here = device.is_cuda() ? "this GPU" : "this CPU";
    const std::string tables = limits_table(limits, here) + "\n" + paths_table(results, limits) + layer_tables(results, layers);
    std::printf("%s", tables.c_str());
    if (!out_dir.empty()) {
      std::ostringstream command;
      command << "bench_roofline" << (device.is_cuda() ? " --device cuda" : "") << " --seconds " << seconds << " --threads "
              << threads << (layers ? " --layers " + std::to_string(layers) : "");
      const std::string written = utc_timestamp(), machine = (machine_label.empty() ? cpu_model() : machine_label) + ", " +
                                  std::to_string(std::thread::hardware_concurrency()) + " cores; libtorch " + TORCH_VERSION;
      const std::string header = "# Each hot path against " + here + "'s own limits\n\nWritten " + written + " by `" +
                                 command.str() + "` at revision " + git_revision() + "; " + machine + ". GFLOP/s = 2 x " +
                                 "the MACs of the convolutions and matrix products (counted from the shapes they ran " +
                                 "with) / the time of the whole call.\n\n";
      nlohmann::json json = results_json(results, limits);
      json["written"] = {{"time", written}, {"command", command.str()}, {"revision", git_revision()}, {"machine", machine}};
      make_parent_dirs(out_dir + "/table.md");
      write_file_atomically(out_dir + "/table.md", header + tables);
      write_file_atomically(out_dir + "/results.json", json.dump(2) + "\n");
      std::fprintf(stderr, "roofline: wrote %s/table.md and results.json\n", out_dir.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_roofline: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
