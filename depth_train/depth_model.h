// DepthModel: the inference API the agent and the evaluation call on every frame. Load a depth model file
// once; predict() takes a batch of uint8 RGB frames of any size and returns metric depth (the model's
// stored scale / disparity) at that size: frames are resized to the network's input and disparities back
// (depth_train/network_input.h). No gradients; batches of at most max_batch run at a fixed size, so a frame's result does not
// depend on what it is batched with. LibTorch stays out of this header.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "depth_train/precision.h"

namespace dcuprl {

class Config;

// How predict() runs the network: eager (LibTorch's modules; every device and precision) or frozen
// (depth_train/frozen_disp_net.h: BatchNorm folded, oneDNN-prepacked weights; fp32 on the CPU only). Their
// depths differ by float rounding, so an agent's run is another sample of its seed under the other one.
enum class DepthGraph { eager, frozen };
const char* depth_graph_name(DepthGraph g);
// The config key depth.inference_graph (default eager); InputError naming the key and its origin otherwise.
DepthGraph read_depth_graph(const Config& config);

class DepthModel {
 public:
  // device: cpu | cuda | auto (cuda when this LibTorch has it). InputError names the file on bad input.
  // precision: as resolved by resolve_precision() (bf16 runs the network under autocast; depth is fp32).
  // graph frozen with bf16 or a CUDA device: InputError.
  static std::unique_ptr<DepthModel> load(const std::string& path, const std::string& device = "cpu",
                                          int max_batch = 32, Precision precision = Precision::fp32,
                                          DepthGraph graph = DepthGraph::eager);
  ~DepthModel();

  int width() const;   // the network's input size
  int height() const;
  double scale() const;
  const std::string& scale_kind() const;
  const std::string& sha256() const;
  const std::string& path() const;
  Precision precision() const;
  DepthGraph graph() const;
  // rgb [n,frame_height,frame_width,3] -> depth [n,frame_height,frame_width] metres.
  void predict(const uint8_t* rgb, int64_t n, int frame_width, int frame_height, float* depth) const;

 private:
  DepthModel();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dcuprl
