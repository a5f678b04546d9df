// What the LibTorch benchmarks share, each from a fixed seed: the thread count, one depth training step's
// inputs, a depth model file of untrained weights, a replay batch of random frames. LibTorch and header-only
// libraries only (tools/gpu builds bench_roofline with them on a machine without Debian's libraries).
#pragma once
#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "depth_train/depth_networks.h"
#include "rl_train/replay_buffer.h"

namespace dcuprl {

// DCUPRL_THREADS, else the process's thread budget (all cores).
int bench_threads();

// One SC-SfMLearner training step's inputs at width x height from seed 0, on `device`: the two networks, Adam
// over both, a random snippet batch and intrinsics of a 90-degree camera.
struct TrainStepInputs {
  TrainStepInputs(int64_t batch, int width = 160, int height = 128, torch::Device device = torch::kCPU);
  DispResNet disp{nullptr};
  PoseResNet pose{nullptr};
  std::unique_ptr<torch::optim::Adam> adam;
  torch::Tensor tgt, K;
  std::vector<torch::Tensor> refs;
};

// A depth model file (temp folder, `name`) of untrained ResNet18 networks whose input is width x height.
std::string untrained_depth_model(const std::string& name, int width = 160, int height = 128);

// A replay batch of random frame_size x frame_size stacks of `stack` depth frames, from `seed`.
ReplayBatch random_replay_batch(int64_t batch, int frame_size, int stack = 3, uint64_t seed = 1);

}  // namespace dcuprl
