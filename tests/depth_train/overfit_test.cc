// Learning check: DispResNet + PoseResNet trained on one small snippet of simulator frames cut the total
// SC-SfMLearner loss clearly. Bounded: 64 x 64 inputs, a fixed number of iterations.
#include <gtest/gtest.h>

#include <ATen/Parallel.h>

#include <cstdio>

#include "collect/world.h"
#include "depth_train/depth_networks.h"
#include "depth_train/snippet_objective.h"

using namespace dcuprl;
namespace F = torch::nn::functional;

namespace {

torch::Tensor frame(const World& world, const VehicleState& s, int64_t h, int64_t w) {
  const PinholeCamera& cam = world.camera();
  std::vector<uint8_t> rgb(static_cast<size_t>(cam.width) * cam.height * 3);
  std::vector<float> depth(static_cast<size_t>(cam.width) * cam.height);
  world.render(s, rgb.data(), depth.data());
  torch::Tensor t = torch::from_blob(rgb.data(), {1, cam.height, cam.width, 3}, torch::kByte).permute({0, 3, 1, 2});
  t = t.to(torch::kFloat) / 255.0;
  return F::interpolate(t, F::InterpolateFuncOptions().size(std::vector<int64_t>{h, w}).mode(torch::kArea));
}

}  // namespace

TEST(DepthLearning, OverfittingOneSnippetCutsTheLoss) {
  at::set_num_threads(2);
  torch::manual_seed(0);
  auto world = World::load("stage1");
  const int64_t H = 64, W = 64;  // divisible by 32, as the encoder needs
  const VehicleState mid{2.6, -3.3, 2.0, 2.4};
  const torch::Tensor tgt = normalize_images(frame(*world, mid, H, W));
  const std::vector<torch::Tensor> refs = {normalize_images(frame(*world, integrate(mid, {-1.0, 0.2, -0.2}, 0.25), H, W)),
                                           normalize_images(frame(*world, integrate(mid, {1.0, -0.2, 0.2}, 0.25), H, W))};
  const PinholeCamera& cam = world->camera();
  const double sx = static_cast<double>(W) / cam.width, sy = static_cast<double>(H) / cam.height;
  const torch::Tensor K = torch::tensor({cam.fx * sx, 0.0, cam.cx * sx, 0.0, cam.fy * sy, cam.cy * sy, 0.0, 0.0, 1.0},
                                        torch::kFloat).view({1, 3, 3});
  DispResNet disp(18, 1);
  PoseResNet pose;
  std::vector<torch::Tensor> params = disp->parameters();
  for (const auto& p : pose->parameters()) params.push_back(p);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(2e-4));
  const LossWeights weights;
  double first = 0, last = 0;
  const int iterations = 90;  // ~30 s alone on 2 cores; more under a parallel ctest
  for (int it = 0; it < iterations; ++it) {
    const SnippetLoss loss = snippet_objective(disp, pose, tgt, refs, K, weights);
    adam.zero_grad();
    loss.total.backward();
    adam.step();
    const double value = loss.total.item<double>();
    ASSERT_TRUE(std::isfinite(value));
    if (it == 0) first = value;
    if (it == 0 || it == iterations - 1) std::printf("it %d photometric %.4f smoothness %.4f geometry %.4f\n", it, loss.photometric.item<double>(), loss.smoothness.item<double>(), loss.geometry.item<double>());
    last = value;
  }
  EXPECT_LT(last, 0.7 * first) << "first " << first << ", last " << last;
  std::printf("total loss %.4f -> %.4f in %d iterations\n", first, last, iterations);
}
