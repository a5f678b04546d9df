// SC-SfMLearner's losses (REFERENCE.md): photometric 0.15 L1 + 0.85 SSIM with the auto-mask and the
// self-discovered mask, geometry consistency, and edge-aware smoothness on mean-normalised depth. The
// images are the normalised network inputs, as in the reference (its L1 clamp and SSIM constants act on
// normalised values).
#pragma once
#include <torch/torch.h>

#include <vector>

namespace dcuprl {

struct LossWeights {
  double photometric = 1.0, smoothness = 0.1, geometry = 0.5;
  bool auto_mask = true, ssim = true, self_discovered_mask = true;
  // SC-Depth's later release (sc_depth_pl, its "min optimize", on by default there): each pixel's photometric
  // and geometry errors come from the one of the 2 x references warps whose colour difference is smallest, so
  // a pixel hidden in one frame (behind an obstacle's edge) is matched in another. false: SC-SfMLearner-
  // Release's mean over every pair and direction, the paper's.
  bool best_reference = false;
  // The reference's masked mean returns 0 when the mask holds <= 10,000 values (of 832 x 256 x 3 x 4);
  // we keep its intent with a fraction of the values, so small test images are not silently zeroed.
  double min_mask_fraction = 0.001;
  // Not in SC-SfMLearner: a ground-truth term for a warm start where labels exist (the simulator renders
  // them). 0 keeps the paper's purely self-supervised objective.
  double supervision = 0.0;
  // Not in SC-SfMLearner either: the declared pose warm start (depth.<stage>.pose_warmup). Above 0,
  // snippet_objective warps with the true relative poses and adds this weight x PoseNet's L1 against them;
  // 0 keeps the paper's objective.
  double pose_supervision = 0.0;
  // During the warm start, whether PoseNet runs and is regressed at all (depth.warmup_trains_pose_net). A
  // profile whose warm start covers every iteration never uses PoseNet's poses, and its four passes are
  // about a third of an iteration (README, depth_train).
  bool warmup_trains_pose = true;
  // Whether the warp uses the true poses while PoseNet is regressed on them (the warm start) or PoseNet's
  // own (depth.<stage>.pose_regression beyond the warm start: the regression keeps PoseNet near the truth
  // while its poses already drive the depth).
  bool true_pose_warp = true;
  // Beyond the warm start, while PoseNet is regressed: whether it learns from the regression alone (its poses
  // drive the warp without a gradient back to it; depth.pose_regression_alone) or from the photometric terms too.
  bool pose_regression_alone = false;
};

// (1 - SSIM) / 2, clamped to [0, 1], over 3x3 windows with reflection padding; [B,C,H,W].
torch::Tensor ssim_loss_map(const torch::Tensor& x, const torch::Tensor& y);
// sum(value * mask) / sum(mask), 0 when the mask is (nearly) empty; mask broadcast over channels.
torch::Tensor mean_on_mask(const torch::Tensor& value, const torch::Tensor& mask, double min_fraction);
torch::Tensor smoothness_loss(const torch::Tensor& depth, const torch::Tensor& image);
// mean |log depth - log gt| over pixels with finite ground truth in (1 mm, far_m); [B,1,H,W].
torch::Tensor log_depth_l1(const torch::Tensor& depth, const torch::Tensor& gt, double far_m);

struct PairLoss {
  torch::Tensor photometric, geometry;
};
// One direction's per-pixel maps: photometric error per channel [B,C,H,W] (self-discovered mask applied), and
// [B,1,H,W] the colour difference (the best_reference choice), geometry inconsistency, where the pixel counts.
struct PairMaps {
  torch::Tensor photometric, colour, geometry, valid;
};
PairMaps pairwise_maps(const torch::Tensor& tgt_image, const torch::Tensor& ref_image, const torch::Tensor& tgt_depth,
                       const torch::Tensor& ref_depth, const torch::Tensor& pose, const torch::Tensor& K,
                       const LossWeights& weights);
// One direction of one pair: tgt warped from ref with tgt_depth and pose T_ref<-tgt.
PairLoss pairwise_loss(const torch::Tensor& tgt_image, const torch::Tensor& ref_image, const torch::Tensor& tgt_depth,
                       const torch::Tensor& ref_depth, const torch::Tensor& pose, const torch::Tensor& K,
                       const LossWeights& weights);

struct SnippetLoss {
  torch::Tensor total, photometric, smoothness, geometry, supervision, pose;
};
// A snippet (target, references): depths per scale (full resolution first), poses T_ref<-tgt and their
// inverses T_tgt<-ref from PoseNet, K at full resolution. Both directions of every pair, every scale
// (images and K are resized to each depth's scale); with best_reference, each scale's per-pixel best of
// them, counted once per direction so that the weights keep their balance.
SnippetLoss snippet_loss(const torch::Tensor& tgt_image, const std::vector<torch::Tensor>& ref_images,
                         const std::vector<torch::Tensor>& tgt_depths,
                         const std::vector<std::vector<torch::Tensor>>& ref_depths,
                         const std::vector<torch::Tensor>& poses, const std::vector<torch::Tensor>& poses_inv,
                         const torch::Tensor& K, const LossWeights& weights);

}  // namespace dcuprl
