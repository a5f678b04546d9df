#include "depth_train/snippet_objective.h"

namespace dcuprl {

SnippetLoss snippet_objective(DispResNet& disp, PoseResNet& pose, const torch::Tensor& target,
                              const std::vector<torch::Tensor>& references, const torch::Tensor& K,
                              const LossWeights& weights, const torch::Tensor& target_gt, double far_m,
                              const torch::Tensor& ref_from_target, const torch::Tensor& target_from_ref,
                              const NetworkPasses& passes) {
  const bool cuda = target.is_cuda();
  const int64_t n_images = 1 + static_cast<int64_t>(references.size());
  // Depth at every scale of each image: [image][scale], the target first.
  auto depths_of_images = [&](const std::vector<torch::Tensor>& images) {
    std::vector<std::vector<torch::Tensor>> depths(images.size());
    const AutocastGuard autocast(passes.precision, cuda);
    auto add = [&](size_t i, const torch::Tensor& disparity) { depths[i].push_back(1.0 / disparity.to(torch::kFloat)); };
    if (passes.joint) {
      for (const auto& d : disp->forward(torch::cat(images), n_images)) {
        const auto parts = d.chunk(n_images);
        for (size_t i = 0; i < images.size(); ++i) add(i, parts[i]);
      }
    } else {
      for (size_t i = 0; i < images.size(); ++i) {
        for (const auto& d : disp->forward(images[i])) add(i, d);
      }
    }
    return depths;
  };
  // PoseNet both ways for every reference: {target -> reference r, reference r -> target}.
  auto poses_both_ways = [&](std::vector<torch::Tensor>& forward, std::vector<torch::Tensor>& inverse) {
    const AutocastGuard autocast(passes.precision, cuda);
    if (passes.joint) {
      std::vector<torch::Tensor> from, to;
      for (const auto& r : references) {
        from.insert(from.end(), {target, r});
        to.insert(to.end(), {r, target});
      }
      const int64_t pairs = 2 * static_cast<int64_t>(references.size());
      const auto parts = pose->forward(torch::cat(from), torch::cat(to), pairs).to(torch::kFloat).chunk(pairs);
      for (size_t r = 0; r < references.size(); ++r) {
        forward.push_back(parts[2 * r]);
        inverse.push_back(parts[2 * r + 1]);
      }
      return;
    }
    for (const auto& r : references) {
      forward.push_back(pose->forward(target, r).to(torch::kFloat));
      inverse.push_back(pose->forward(r, target).to(torch::kFloat));
    }
  };
  // Pose warm start: the warp uses the true poses (the depth network learns from the photometric loss as
  // if PoseNet were right) while PoseNet regresses them; afterwards PoseNet's own poses drive the warp,
  // still regressed on the true ones while weights.true_pose_warp is false.
  const bool regress = weights.pose_supervision > 0 && ref_from_target.defined() && target_from_ref.defined();
  const bool warm_start = regress && weights.true_pose_warp;
  const bool run_pose = !warm_start || weights.warmup_trains_pose;
  std::vector<torch::Tensor> images = {target};
  images.insert(images.end(), references.begin(), references.end());
  std::vector<std::vector<torch::Tensor>> reference_depths = depths_of_images(images);
  const std::vector<torch::Tensor> target_depths = reference_depths.front();
  reference_depths.erase(reference_depths.begin());
  std::vector<torch::Tensor> poses, poses_inv, warp_poses, warp_poses_inv;
  if (run_pose) poses_both_ways(poses, poses_inv);
  const bool detach = regress && !warm_start && weights.pose_regression_alone;
  for (size_t r = 0; r < references.size(); ++r) {
    if (warm_start) {
      warp_poses.push_back(ref_from_target[static_cast<int64_t>(r)]);
      warp_poses_inv.push_back(target_from_ref[static_cast<int64_t>(r)]);
    } else {
      warp_poses.push_back(detach ? poses[r].detach() : poses[r]);
      warp_poses_inv.push_back(detach ? poses_inv[r].detach() : poses_inv[r]);
    }
  }
  SnippetLoss loss = snippet_loss(target, references, target_depths, reference_depths, warp_poses, warp_poses_inv, K, weights);
  if (weights.supervision > 0 && target_gt.defined()) {
    loss.supervision = log_depth_l1(target_depths[0], target_gt, far_m);
    loss.total = loss.total + weights.supervision * loss.supervision;
  }
  if (regress && run_pose) {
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
