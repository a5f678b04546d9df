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

TrainStepInputs::TrainStepInputs(int64_t batch, int width, int height) {
  torch::manual_seed(0);
  disp = DispResNet(18, 1);
  pose = PoseResNet();
  std::vector<torch::Tensor> params = disp->parameters();
  for (const auto& p : pose->parameters()) params.push_back(p);
  adam = std::make_unique<torch::optim::Adam>(params, torch::optim::AdamOptions(1e-4));
  auto image = [&] { return normalize_images(torch::rand({batch, 3, height, width})); };
  tgt = image();
  refs = {image(), image()};
  const float f = 0.5f * static_cast<float>(width);
  K = torch::tensor({f, 0.0f, 0.5f * width, 0.0f, f, 0.5f * height, 0.0f, 0.0f, 1.0f}).view({1, 3, 3}).repeat({batch, 1, 1});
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

ReplayBuffer filled_replay(bool prioritized, int frame_size) {
  ReplayOptions o;
  o.capacity = 10000;
  o.prioritized = prioritized;
  o.frame_size = frame_size;
  ReplayBuffer r(o);
  Rng rng(1);
  std::vector<uint8_t> frame(r.frame_bytes());
  const float a[2] = {0.1f, 0.2f};
  for (int e = 0; e < 10; ++e) {
    for (auto& v : frame) v = static_cast<uint8_t>(rng.uniform_int(256));
    r.start_episode(frame.data());
    for (int t = 0; t < 999; ++t) {
      frame[static_cast<size_t>(t) % frame.size()] = static_cast<uint8_t>(t);
      r.add_step(a, 0.01f, false, frame.data());
    }
  }
  return r;
}

}  // namespace dcuprl
