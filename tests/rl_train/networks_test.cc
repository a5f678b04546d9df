// The critic's optional LayerNorm (rl.critic_layernorm, RLPD): with it each hidden layer is normalised, so the
// twin Q values do not change when a layer's weights and bias are scaled by a positive factor; without it
// (CURL's critic) they do.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>

#include "rl_train/networks.h"

using namespace dcuprl;

namespace {

// The largest change of Q1 and Q2 on a fixed input when the first Linear of each Q MLP is scaled by 3.
double change_when_first_layer_scaled(bool layernorm) {
  torch::manual_seed(0);
  NetworkShape s;
  s.crop = 20;
  s.hidden = 16;
  s.critic_layernorm = layernorm;
  Critic critic(ConvTrunk(s.in_channels, s.crop), s);
  const torch::Tensor features = torch::randn({4, s.feature_dim}), action = torch::rand({4, 2}) * 2 - 1;
  torch::NoGradGuard no_grad;
  const auto [q1, q2] = critic->q_of(features, action);
  for (auto* q : {&critic->q1, &critic->q2}) {
    auto first = (*q)->ptr(0)->as<torch::nn::Linear>();
    first->weight.mul_(3.0);
    first->bias.mul_(3.0);
  }
  const auto [s1, s2] = critic->q_of(features, action);
  return std::max((s1 - q1).abs().max().item<double>(), (s2 - q2).abs().max().item<double>());
}

}  // namespace

TEST(CriticLayerNorm, QIsInvariantToAHiddenLayersScaleWithItAndNotWithout) {
  EXPECT_LT(change_when_first_layer_scaled(true), 1e-4);
  EXPECT_GT(change_when_first_layer_scaled(false), 1e-3);
}
