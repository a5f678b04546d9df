#include "rl_train/observation_source.h"

#include <cstring>

#include "collect/observation.h"
#include "collect/vector_env.h"
#include "core/error.h"
#include "depth_train/depth_model.h"

namespace dcuprl {

ObservationSource::ObservationSource(FrameKind kind, const std::string& depth_model_path, int size, int max_batch,
                                     const std::string& device, Precision precision, DepthGraph graph)
    : kind_(kind), size_(size) {
  if (kind == FrameKind::predicted_depth) {
    if (depth_model_path.empty()) throw InputError("--depth-model is required unless --depth-source groundtruth");
    model_ = DepthModel::load(depth_model_path, device, max_batch, precision, graph);
  }
}

ObservationSource::~ObservationSource() = default;

size_t ObservationSource::frame_bytes() const {
  return static_cast<size_t>(frame_channels()) * static_cast<size_t>(size_) * static_cast<size_t>(size_);
}

void ObservationSource::observe(const VectorEnv& env, const std::vector<int>& envs, uint8_t* out) {
  const auto& cam = env.world().camera();
  const int W = cam.width, H = cam.height;
  const size_t pixels = static_cast<size_t>(W) * static_cast<size_t>(H);
  const double far_m = cam.far_m;
  if (kind_ == FrameKind::predicted_depth) {
    rgb_.resize(envs.size() * pixels * 3);
    depth_.resize(envs.size() * pixels);
    for (size_t k = 0; k < envs.size(); ++k) std::memcpy(rgb_.data() + k * pixels * 3, env.rgb(envs[k]), pixels * 3);
    model_->predict(rgb_.data(), static_cast<int64_t>(envs.size()), W, H, depth_.data());
  }
  for (size_t k = 0; k < envs.size(); ++k) {
    uint8_t* dst = out + k * frame_bytes();
    switch (kind_) {
      case FrameKind::predicted_depth: depth_observation(depth_.data() + k * pixels, W, H, far_m, size_, dst); break;
      case FrameKind::groundtruth_depth: depth_observation(env.depth(envs[k]), W, H, far_m, size_, dst); break;
      case FrameKind::rgb: rgb_observation(env.rgb(envs[k]), W, H, size_, dst); break;
    }
  }
}

}  // namespace dcuprl
