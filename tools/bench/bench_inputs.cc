#include "tools/bench/bench_inputs.h"

#include <cstdlib>
#include <filesystem>

#include "core/rng.h"
#include "core/threads.h"
#include "depth_train/model_file.h"

namespace dcuprl {

int bench_threads() {
  const char* env = std::getenv("DCUPRL_THREADS");
  return env ? std::atoi(env) : thread_budget();
}

TrainStepInputs::TrainStepInputs(int64_t batch, int width, int height, torch::Device device) {
  torch::manual_seed(0);
  disp = DispResNet(18, 1);
  pose = PoseResNet();
  disp->to(device);
  pose->to(device);
  std::vector<torch::Tensor> params = disp->parameters();
  for (const auto& p : pose->parameters()) params.push_back(p);
  adam = std::make_unique<torch::optim::Adam>(params, torch::optim::AdamOptions(1e-4));
  auto image = [&] { return normalize_images(torch::rand({batch, 3, height, width})).to(device); };
  tgt = image();
  refs = {image(), image()};
  const float f = 0.5f * static_cast<float>(width);
  K = torch::tensor({f, 0.0f, 0.5f * width, 0.0f, f, 0.5f * height, 0.0f, 0.0f, 1.0f}).view({1, 3, 3}).repeat({batch, 1, 1}).to(device);
}

std::string untrained_depth_model(const std::string& name, int width, int height) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  DispResNet disp(18, 1);
  PoseResNet pose;
  DepthModelMeta meta;
  meta.width = width;
  meta.height = height;
  save_depth_model(path, disp, pose, meta);
  return path;
}

ReplayBatch random_replay_batch(int64_t batch, int frame_size, int stack, uint64_t seed) {
  Rng rng(seed);
  ReplayBatch b;
  b.size = batch;
  b.obs.resize(static_cast<size_t>(batch * stack * frame_size * frame_size));
  b.next_obs.resize(b.obs.size());
  for (auto& v : b.obs) v = static_cast<uint8_t>(rng.uniform_int(256));
  for (auto& v : b.next_obs) v = static_cast<uint8_t>(rng.uniform_int(256));
  for (int64_t k = 0; k < batch; ++k) {
    b.action.push_back(static_cast<float>(2 * rng.uniform() - 1));
    b.action.push_back(static_cast<float>(2 * rng.uniform() - 1));
    b.reward.push_back(0.01f);
    b.not_done.push_back(1.0f);
    b.weight.push_back(1.0f);
    b.slot.push_back(k);
  }
  return b;
}

}  // namespace dcuprl
