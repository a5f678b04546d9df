#include "depth_train/losses.h"

#include "depth_train/inverse_warp.h"

namespace dcuprl {

namespace F = torch::nn::functional;

torch::Tensor ssim_loss_map(const torch::Tensor& x_in, const torch::Tensor& y_in) {
  constexpr double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  const auto pad = F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect);
  const torch::Tensor x = F::pad(x_in, pad), y = F::pad(y_in, pad);
  auto pool = [](const torch::Tensor& t) { return F::avg_pool2d(t, F::AvgPool2dFuncOptions(3).stride(1)); };
  const torch::Tensor mu_x = pool(x), mu_y = pool(y);
  const torch::Tensor sigma_x = pool(x * x) - mu_x * mu_x;
  const torch::Tensor sigma_y = pool(y * y) - mu_y * mu_y;
  const torch::Tensor sigma_xy = pool(x * y) - mu_x * mu_y;
  const torch::Tensor n = (2 * mu_x * mu_y + C1) * (2 * sigma_xy + C2);
  const torch::Tensor d = (mu_x * mu_x + mu_y * mu_y + C1) * (sigma_x + sigma_y + C2);
  return ((1 - n / d) / 2).clamp(0, 1);
}

torch::Tensor mean_on_mask(const torch::Tensor& value, const torch::Tensor& mask, double min_fraction) {
  const torch::Tensor m = mask.expand_as(value);
  const torch::Tensor count = m.sum();
  if (count.item<double>() <= min_fraction * static_cast<double>(m.numel())) return torch::zeros({}, value.options());
  return (value * m).sum() / count;
}

torch::Tensor smoothness_loss(const torch::Tensor& depth, const torch::Tensor& image) {
  const torch::Tensor d = depth / (depth.mean({2, 3}, true) + 1e-7);
  auto dx = [](const torch::Tensor& t) { return (t.slice(3, 0, -1) - t.slice(3, 1)).abs(); };
  auto dy = [](const torch::Tensor& t) { return (t.slice(2, 0, -1) - t.slice(2, 1)).abs(); };
  const torch::Tensor grad_x = dx(d) * torch::exp(-dx(image).mean(1, true));
  const torch::Tensor grad_y = dy(d) * torch::exp(-dy(image).mean(1, true));
  return grad_x.mean() + grad_y.mean();
}

torch::Tensor log_depth_l1(const torch::Tensor& depth, const torch::Tensor& gt, double far_m) {
  const torch::Tensor valid = torch::isfinite(gt) & (gt > 1e-3) & (gt < far_m);
  const torch::Tensor safe_gt = torch::where(valid, gt, torch::ones_like(gt));
  const torch::Tensor m = valid.to(depth.scalar_type());
  return ((depth.log() - safe_gt.log()).abs() * m).sum() / m.sum().clamp_min(1.0);
}

PairMaps pairwise_maps(const torch::Tensor& tgt_image, const torch::Tensor& ref_image, const torch::Tensor& tgt_depth,
                       const torch::Tensor& ref_depth, const torch::Tensor& pose, const torch::Tensor& K,
                       const LossWeights& w) {
  const WarpResult warp = inverse_warp(ref_image, tgt_depth, ref_depth, pose, K);
  const torch::Tensor l1 = (tgt_image - warp.warped).abs().clamp(0, 1);
  const torch::Tensor colour = l1.mean(1, true);
  const torch::Tensor diff_depth =
      ((warp.computed_depth - warp.projected_depth).abs() / (warp.computed_depth + warp.projected_depth)).clamp(0, 1);
  torch::Tensor valid = warp.valid;
  if (w.auto_mask) {
    // Keep pixels that warping explains better than standing still (static scenes, no motion).
    const torch::Tensor better = colour < (tgt_image - ref_image).abs().mean(1, true);
    valid = better.to(valid.scalar_type()) * valid;
  }
  torch::Tensor diff_image = w.ssim ? 0.15 * l1 + 0.85 * ssim_loss_map(tgt_image, warp.warped) : l1;
  if (w.self_discovered_mask) diff_image = diff_image * (1 - diff_depth);
  return {diff_image, colour, diff_depth, valid};
}

PairLoss pairwise_loss(const torch::Tensor& tgt_image, const torch::Tensor& ref_image, const torch::Tensor& tgt_depth,
                       const torch::Tensor& ref_depth, const torch::Tensor& pose, const torch::Tensor& K,
                       const LossWeights& w) {
  const PairMaps m = pairwise_maps(tgt_image, ref_image, tgt_depth, ref_depth, pose, K, w);
  return {mean_on_mask(m.photometric, m.valid, w.min_mask_fraction), mean_on_mask(m.geometry, m.valid, w.min_mask_fraction)};
}

SnippetLoss snippet_loss(const torch::Tensor& tgt_image, const std::vector<torch::Tensor>& ref_images,
                         const std::vector<torch::Tensor>& tgt_depths,
                         const std::vector<std::vector<torch::Tensor>>& ref_depths,
                         const std::vector<torch::Tensor>& poses, const std::vector<torch::Tensor>& poses_inv,
                         const torch::Tensor& K, const LossWeights& w) {
  torch::Tensor photometric = torch::zeros({}, tgt_image.options());
  torch::Tensor geometry = torch::zeros({}, tgt_image.options());
  const int64_t H = tgt_image.size(2);
  for (size_t s = 0; s < tgt_depths.size(); ++s) {
    const int64_t h = tgt_depths[s].size(2), wdt = tgt_depths[s].size(3);
    torch::Tensor tgt = tgt_image, K_s = K;
    std::vector<torch::Tensor> refs = ref_images;
    if (h != H) {
      const auto resize = F::InterpolateFuncOptions().size(std::vector<int64_t>{h, wdt}).mode(torch::kArea);
      tgt = F::interpolate(tgt_image, resize);
      for (auto& r : refs) r = F::interpolate(r, resize);
      const double scale = static_cast<double>(h) / static_cast<double>(H);
      K_s = K.clone();
      K_s.slice(1, 0, 2).mul_(scale);  // fx, cx, fy, cy rows scale with the image (centres at +0.5 stay consistent)
    }
    std::vector<PairMaps> directions;
    for (size_t r = 0; r < refs.size(); ++r) {
      directions.push_back(pairwise_maps(tgt, refs[r], tgt_depths[s], ref_depths[r][s], poses[r], K_s, w));
      directions.push_back(pairwise_maps(refs[r], tgt, ref_depths[r][s], tgt_depths[s], poses_inv[r], K_s, w));
    }
    if (w.best_reference) {
      std::vector<torch::Tensor> colour, valid, photo, geo;
      for (const PairMaps& d : directions) {
        colour.push_back(d.colour);
        valid.push_back(d.valid);
        photo.push_back(d.photometric.mean(1, true));
        geo.push_back(d.geometry);
      }
      const torch::Tensor best = torch::cat(colour, 1).argmin(1, true);
      const torch::Tensor best_valid = torch::cat(valid, 1).gather(1, best);
      const double count = static_cast<double>(directions.size());
      photometric = photometric + count * mean_on_mask(torch::cat(photo, 1).gather(1, best), best_valid, w.min_mask_fraction);
      geometry = geometry + count * mean_on_mask(torch::cat(geo, 1).gather(1, best), best_valid, w.min_mask_fraction);
    } else {
      for (const PairMaps& d : directions) {
        photometric = photometric + mean_on_mask(d.photometric, d.valid, w.min_mask_fraction);
        geometry = geometry + mean_on_mask(d.geometry, d.valid, w.min_mask_fraction);
      }
    }
  }
  // As SC-SfMLearner's compute_smooth_loss: the target and every reference, at full resolution.
  torch::Tensor smoothness = smoothness_loss(tgt_depths[0], tgt_image);
  for (size_t r = 0; r < ref_images.size(); ++r) smoothness = smoothness + smoothness_loss(ref_depths[r][0], ref_images[r]);
  SnippetLoss out;
  out.photometric = photometric;
  out.geometry = geometry;
  out.smoothness = smoothness;
  out.supervision = torch::zeros({}, tgt_image.options());
  out.pose = torch::zeros({}, tgt_image.options());
  out.total = w.photometric * photometric + w.smoothness * smoothness + w.geometry * geometry;
  return out;
}

}  // namespace dcuprl
