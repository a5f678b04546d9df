#include "depth_train/snippet_objective.h"

namespace dcuprl {

SnippetLoss snippet_objective(DispResNet& disp, PoseResNet& pose, const torch::Tensor& target,
                              const std::vector<torch::Tensor>& references, const torch::Tensor& K,
                              const LossWeights& weights, const torch::Tensor& target_gt, double far_m) {
  auto depths_of = [&](const torch::Tensor& image) {
    std::vector<torch::Tensor> depths;
    for (const auto& d : disp->forward(image)) depths.push_back(1.0 / d);
    return depths;
  };
  const std::vector<torch::Tensor> target_depths = depths_of(target);
  std::vector<std::vector<torch::Tensor>> reference_depths;
  std::vector<torch::Tensor> poses, poses_inv;
  for (const auto& ref : references) {
    reference_depths.push_back(depths_of(ref));
    poses.push_back(pose->forward(target, ref));
    poses_inv.push_back(pose->forward(ref, target));
  }
  SnippetLoss loss = snippet_loss(target, references, target_depths, reference_depths, poses, poses_inv, K, weights);
  if (weights.supervision > 0 && target_gt.defined()) {
    loss.supervision = log_depth_l1(target_depths[0], target_gt, far_m);
    loss.total = loss.total + weights.supervision * loss.supervision;
  }
  return loss;
}

}  // namespace dcuprl
