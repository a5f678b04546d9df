#include "depth_train/snippet_objective.h"

namespace dcuprl {

SnippetLoss snippet_objective(DispResNet& disp, PoseResNet& pose, const torch::Tensor& target,
                              const std::vector<torch::Tensor>& references, const torch::Tensor& K,
                              const LossWeights& weights, const torch::Tensor& target_gt, double far_m,
                              const torch::Tensor& ref_from_target, const torch::Tensor& target_from_ref,
                              Precision precision) {
  const bool cuda = target.is_cuda();
  auto depths_of = [&](const torch::Tensor& image) {
    std::vector<torch::Tensor> disparities;
    {
      const AutocastGuard autocast(precision, cuda);
      disparities = disp->forward(image);
    }
    std::vector<torch::Tensor> depths;
    for (const auto& d : disparities) depths.push_back(1.0 / d.to(torch::kFloat));
    return depths;
  };
  auto pose_of = [&](const torch::Tensor& from, const torch::Tensor& to) {
    const AutocastGuard autocast(precision, cuda);
    return pose->forward(from, to).to(torch::kFloat);
  };
  // Pose warm start: the warp uses the true poses (the depth network learns from the photometric loss as
  // if PoseNet were right) while PoseNet regresses them; afterwards PoseNet's own poses drive the warp.
  const bool warm_start = weights.pose_supervision > 0 && ref_from_target.defined() && target_from_ref.defined();
  const bool run_pose = !warm_start || weights.warmup_trains_pose;
  const std::vector<torch::Tensor> target_depths = depths_of(target);
  std::vector<std::vector<torch::Tensor>> reference_depths;
  std::vector<torch::Tensor> poses, poses_inv, warp_poses, warp_poses_inv;
  for (size_t r = 0; r < references.size(); ++r) {
    reference_depths.push_back(depths_of(references[r]));
    if (run_pose) {
      poses.push_back(pose_of(target, references[r]));
      poses_inv.push_back(pose_of(references[r], target));
    }
    warp_poses.push_back(warm_start ? ref_from_target[static_cast<int64_t>(r)] : poses[r]);
    warp_poses_inv.push_back(warm_start ? target_from_ref[static_cast<int64_t>(r)] : poses_inv[r]);
  }
  SnippetLoss loss = snippet_loss(target, references, target_depths, reference_depths, warp_poses, warp_poses_inv, K, weights);
  if (weights.supervision > 0 && target_gt.defined()) {
    loss.supervision = log_depth_l1(target_depths[0], target_gt, far_m);
    loss.total = loss.total + weights.supervision * loss.supervision;
  }
  if (warm_start && run_pose) {
    torch::Tensor l1 = torch::zeros({}, target.options());
    for (size_t r = 0; r < poses.size(); ++r) {
      const int64_t k = static_cast<int64_t>(r);
      l1 = l1 + (poses[r] - ref_from_target[k]).abs().mean() + (poses_inv[r] - target_from_ref[k]).abs().mean();
    }
    loss.pose = l1 / static_cast<double>(2 * poses.size());
    loss.total = loss.total + weights.pose_supervision * loss.pose;
  }
  return loss;
}

}  // namespace dcuprl
