// What the benchmarks share, each from a fixed seed: the thread count, one depth training step's inputs, a
// depth model file of untrained weights, and a replay filled with random frames.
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

// One SC-SfMLearner training step's inputs at width x height from seed 0: the two networks, Adam over both, a
// random snippet batch and intrinsics of a 90-degree camera.
struct TrainStepInputs {
  TrainStepInputs(int64_t batch, int width = 160, int height = 128);
  DispResNet disp{nullptr};
  PoseResNet pose{nullptr};
  std::unique_ptr<torch::optim::Adam> adam;
  torch::Tensor tgt, K;
  std::vector<torch::Tensor> refs;
};

// A depth model file (temp folder, `name`) of untrained ResNet18 networks whose input is width x height.
std::string untrained_depth_model(const std::string& name, int width = 160, int height = 128);

// 10,000 random frame_size x frame_size depth frames in 10 episodes.
ReplayBuffer filled_replay(bool prioritized, int frame_size = 100);

}  // namespace dcuprl
