#include "depth_train/snippet_objective.h"

namespace dcuprl {

SnippetLoss snippet_objective(DispResNet& disp, PoseResNet& pose, const torch::Tensor& target,
                              const std::vector<torch::Tensor>& references, const torch::Tensor& K,
                              const LossWeights& weights) {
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
  return snippet_loss(target, references, target_depths, reference_depths, poses, poses_inv, K, weights);
}

}  // namespace dcuprl
