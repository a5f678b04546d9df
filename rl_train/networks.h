// CURL-SAC's networks (REFERENCE.md, CURL): a conv trunk (4 x 3x3 conv, 32 filters, strides 2-1-1-1, ReLU)
// shared by the critic and the actor, each with its own Linear -> feature_dim + LayerNorm head; twin Q MLPs;
// a tanh-squashed Gaussian actor with log_std squashed into [-10, 2]. Orthogonal init for Linear,
// delta-orthogonal for conv.
#pragma once
#include <torch/torch.h>

#include "depth_train/precision.h"

namespace dcuprl {

struct NetworkShape {
  int in_channels = 3;  // stack x channels per frame
  int crop = 84;
  int feature_dim = 50;
  int hidden = 1024;
  int action_dim = 2;
  // LayerNorm after each hidden layer of the twin Q MLPs (RLPD, Ball et al. 2023); CURL's critic has none.
  bool critic_layernorm = false;
};

struct ConvTrunkImpl : torch::nn::Module {
  ConvTrunkImpl(int in_channels, int crop);
  torch::Tensor forward(const torch::Tensor& obs_uint8);  // -> [B, flat] fp32, obs / 255 inside
  int64_t flat_dim = 0;
  // bf16: the convolutions under autocast (the agent's bulk of work); the output, the heads, the losses and
  // the optimizers stay fp32.
  Precision precision = Precision::fp32;
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
};
TORCH_MODULE(ConvTrunk);

struct EncoderImpl : torch::nn::Module {
  EncoderImpl(ConvTrunk trunk, int feature_dim);
  torch::Tensor forward(const torch::Tensor& obs_uint8);  // head(trunk(obs)); the actor detaches in from_features
  torch::Tensor head(const torch::Tensor& conv_features);  // Linear + LayerNorm on trunk output
  ConvTrunk trunk{nullptr};
  torch::nn::Linear fc{nullptr};
  torch::nn::LayerNorm ln{nullptr};
};
TORCH_MODULE(Encoder);

struct ActorOutput {
  torch::Tensor mu, pi, log_pi, log_std;  // mu and pi tanh-squashed
  torch::Tensor mean;                      // the Gaussian's mean before the tanh (mu = tanh(mean))
};

struct ActorImpl : torch::nn::Module {
  ActorImpl(ConvTrunk shared_trunk, const NetworkShape& shape);
  ActorOutput forward(const torch::Tensor& obs_uint8, bool sample = true);
  ActorOutput from_features(const torch::Tensor& conv_features, bool sample = true);  // features detached inside
  Encoder encoder{nullptr};
  torch::nn::Sequential mlp{nullptr};
  // Parameters the actor's optimizer owns: everything but the trunk shared with the critic.
  std::vector<torch::Tensor> own_parameters();
};
TORCH_MODULE(Actor);

struct CriticImpl : torch::nn::Module {
  CriticImpl(ConvTrunk trunk, const NetworkShape& shape);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs_uint8, const torch::Tensor& action);
  std::pair<torch::Tensor, torch::Tensor> q_of(const torch::Tensor& features, const torch::Tensor& action);
  Encoder encoder{nullptr};
  torch::nn::Sequential q1{nullptr}, q2{nullptr};
};
TORCH_MODULE(Critic);

void orthogonal_init(torch::nn::Module& module);
// Copies every parameter and buffer of `from` into `to` (same architecture).
void copy_parameters(torch::nn::Module& from, torch::nn::Module& to);

}  // namespace dcuprl
