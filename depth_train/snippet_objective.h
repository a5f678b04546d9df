// The SC-SfMLearner objective of one batch of snippets, networks included: disparities of the target and
// both references (depth = 1 / disparity, every scale DispResNet returns), PoseResNet in both directions of
// every pair, then snippet_loss. The trainer, the learning check and the benchmark all call this one.
#pragma once
#include <torch/torch.h>

#include <vector>

#include "depth_train/depth_networks.h"
#include "depth_train/losses.h"
#include "depth_train/precision.h"

namespace dcuprl {

// Images are the normalised network inputs; K [B,3,3] at full resolution. With weights.supervision > 0,
// target_gt [B,1,H,W] (metres; far or non-finite = no label) adds weights.supervision * log_depth_l1. With
// weights.pose_supervision > 0 (the pose warm start), the true poses [2,B,6] (SnippetBatch) drive the warp
// instead of PoseNet's, and weights.pose_supervision * the mean L1 of PoseNet's outputs against them (both
// directions of both pairs) is added, so PoseNet learns them meanwhile (unless weights.warmup_trains_pose is
// false: then PoseNet is not run). With weights.true_pose_warp false, PoseNet's own poses drive the warp and
// the L1 is added all the same.

// How the networks run. precision bf16: their forward passes under autocast, outputs cast back to fp32 (the
// warp needs fp32 pixel coordinates; losses and gradients stay fp32). joint: one DispResNet pass over the
// target and both references together and one PoseResNet pass over both directions of both pairs, instead
// of SC-SfMLearner's three and four passes: the same convolutions at a larger batch, with every BatchNorm
// normalising each image set (target, each reference; each pair's direction) by its own statistics and
// updating its running statistics once per set, in the separate passes' order (resnet.h). So it is the
// reference's objective, loss, gradients and running statistics, to float rounding (tested).
struct NetworkPasses {
  Precision precision = Precision::fp32;
  bool joint = false;
};

SnippetLoss snippet_objective(DispResNet& disp, PoseResNet& pose, const torch::Tensor& target,
                              const std::vector<torch::Tensor>& references, const torch::Tensor& K,
                              const LossWeights& weights, const torch::Tensor& target_gt = {}, double far_m = 100.0,
                              const torch::Tensor& ref_from_target = {}, const torch::Tensor& target_from_ref = {},
                              const NetworkPasses& passes = {});

}  // namespace dcuprl
