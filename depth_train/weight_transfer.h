// Weights between this project's depth networks and the files PyTorch users have: torchvision's ResNet
// state_dicts (resnet18-*.pth, resnet50-*.pth) and SC-SfMLearner's checkpoints (dispnet_*.pth.tar,
// exp_pose_*.pth.tar), loaded by name through one key map (docs/depth.md, "Weights in and out"):
//
//   ours (DispResNet / PoseResNet)   SC-SfMLearner                       torchvision
//   encoder.encoder.<name>           encoder.encoder.<name>              <name>
//   DispResNet decoder.<n>.conv.<p>  decoder.decoder.<n>.conv.conv.<p>   (n < 10: the upconvs)
//                                    decoder.decoder.<n>.conv.<p>        (n >= 10: the disparity heads)
//   PoseResNet decoder.<n>.<p>       decoder.net.<n>.<p>
//
// Every tensor of ours must be in the file with our shape (an error names the file and the tensor);
// the file's tensors we have no place for (the classifier fc.*, disparity heads beyond depth.scales) are
// named in the log.
#pragma once
#include <string>
#include <vector>

#include "depth_train/depth_networks.h"
#include "depth_train/state_dict_file.h"

namespace dcuprl {

struct WeightTransfer {
  int64_t loaded = 0;               // our parameters and buffers set from the file
  std::vector<std::string> unused;  // the file's tensors that have no place in our network
};

// ImageNet-style start of an encoder from a torchvision ResNet state_dict; a 6-channel (PoseNet) encoder
// takes conv1's weights twice, halved, as SC-SfMLearner's --with-pretrain does.
WeightTransfer load_torchvision_encoder(const std::string& path, ResNetEncoder& encoder, int input_images);
WeightTransfer load_scsfm_disp(const std::string& path, DispResNet& disp);
WeightTransfer load_scsfm_pose(const std::string& path, PoseResNet& pose);

// SC-SfMLearner's names for our tensors (what its DispResNet / PoseResNet load_state_dict takes).
NamedTensors scsfm_disp_tensors(DispResNet& disp);
NamedTensors scsfm_pose_tensors(PoseResNet& pose);

}  // namespace dcuprl
