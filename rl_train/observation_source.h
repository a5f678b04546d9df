// Where the agent's frames come from: depth predicted by DepthModel from the rendered RGB (the paper),
// the renderer's ground-truth depth (--depth-source groundtruth, an upper bound), or RGB (CURL classic).
// Each frame is channel-first uint8, frame_channels() x size x size (collect/observation.h).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "depth_train/depth_model.h"
#include "depth_train/precision.h"

namespace dcuprl {

class VectorEnv;

enum class FrameKind { predicted_depth, groundtruth_depth, rgb };

class ObservationSource {
 public:
  // model: required for predicted_depth (its input size must be the camera's); max_batch fixes its batch;
  // precision and graph are the depth network's (precision resolved).
  ObservationSource(FrameKind kind, const std::string& depth_model_path, int size, int max_batch,
                    const std::string& device, Precision precision = Precision::fp32,
                    DepthGraph graph = DepthGraph::eager);
  ~ObservationSource();

  FrameKind kind() const { return kind_; }
  int frame_channels() const { return kind_ == FrameKind::rgb ? 3 : 1; }
  int size() const { return size_; }
  size_t frame_bytes() const;
  const DepthModel* model() const { return model_.get(); }

  // Frames of the listed envs, back to back in out (frame_bytes() each).
  void observe(const VectorEnv& env, const std::vector<int>& envs, uint8_t* out);

 private:
  FrameKind kind_;
  int size_;
  std::unique_ptr<DepthModel> model_;
  std::vector<uint8_t> rgb_;
  std::vector<float> depth_;
};

}  // namespace dcuprl
