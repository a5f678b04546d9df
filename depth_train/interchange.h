// depth_train import / export as library calls: a model file made from torchvision or SC-SfMLearner
// weights (weight_transfer.h), and a model file written as SC-SfMLearner's checkpoints.
#pragma once
#include <cstdint>
#include <string>

namespace dcuprl {

struct TrainSettings;

struct ImportRequest {
  std::string out;              // the model file to write
  std::string encoder_weights;  // torchvision ResNet state_dict: DispResNet's encoder, and PoseResNet's when ResNet18
  std::string pose_encoder_weights;  // a ResNet18 state_dict for PoseResNet's encoder (always ResNet18)
  std::string disp, pose;       // SC-SfMLearner checkpoints: the whole DispResNet / PoseResNet
  int64_t seed = 0;             // what no file sets (decoders, unless a checkpoint gives them) is initialised from it
  std::string registry_path;
  std::string config_json;
};
// Builds the networks of `settings` (depth.layers, depth.scales, depth.width / height), loads the files
// given and writes the model file (stage "import", no metric scale), ready for `pretrain --init`.
void run_import(const TrainSettings& settings, const ImportRequest& req);

struct ExportRequest {
  std::string model;   // a depth model file
  std::string out_dir; // gets dispnet_checkpoint.pth.tar and exp_pose_checkpoint.pth.tar
  std::string registry_path;
};
// SC-SfMLearner's checkpoint layout: {"state_dict": ..., "dcuprl_model": the model file's header as JSON}.
void run_export(const ExportRequest& req);

}  // namespace dcuprl
