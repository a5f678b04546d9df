// The depth model file: a LibTorch archive with DispResNet ("disp"), PoseResNet ("pose") and a JSON
// header ("meta": format dcuprl.depth_model v1, architecture, input size, metric scale and how it was
// obtained). Loading checks format, version, architecture and every parameter's shape, so a file of
// another architecture is an error that names the file and the tensor, not a silent mis-load.
#pragma once
#include <string>

#include "depth_train/depth_networks.h"

namespace dcuprl {

struct DepthModelMeta {
  int layers = 18;
  int width = 160, height = 128;
  double scale = 1.0;                // metric depth = scale / disparity
  std::string scale_kind = "none";   // none | gt_median | fixed
  int64_t iterations = 0;
  std::string stage;                 // pretrain | finetune
  std::string config_json;
};

void save_depth_model(const std::string& path, DispResNet& disp, PoseResNet& pose, const DepthModelMeta& meta);
DepthModelMeta read_depth_model_meta(const std::string& path);
// The number of disparity heads the file's DispResNet has (depth.scales when it was trained).
int disparity_scales_of(const std::string& path);
// Loads weights into networks built for meta.layers; pose may be null.
DepthModelMeta load_depth_model(const std::string& path, DispResNet& disp, PoseResNet* pose);

}  // namespace dcuprl
