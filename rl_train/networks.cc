#include "rl_train/networks.h"

#include <cmath>

#include "rl_train/sac_losses.h"

namespace dcuprl {

namespace nn = torch::nn;

ConvTrunkImpl::ConvTrunkImpl(int in_channels, int crop) {
  c1 = register_module("c1", nn::Conv2d(nn::Conv2dOptions(in_channels, 32, 3).stride(2)));
  c2 = register_module("c2", nn::Conv2d(nn::Conv2dOptions(32, 32, 3)));
  c3 = register_module("c3", nn::Conv2d(nn::Conv2dOptions(32, 32, 3)));
  c4 = register_module("c4", nn::Conv2d(nn::Conv2dOptions(32, 32, 3)));
  const int64_t side = (crop - 3) / 2 + 1 - 6;  // 84 -> 41 -> 35
  flat_dim = 32 * side * side;
}

torch::Tensor ConvTrunkImpl::forward(const torch::Tensor& obs_uint8) {
  torch::Tensor x = obs_uint8.to(torch::kFloat) / 255.0;
  const AutocastGuard autocast(precision, x.is_cuda());
  x = torch::relu(c1(x));
  x = torch::relu(c2(x));
  x = torch::relu(c3(x));
  x = torch::relu(c4(x));
  return x.flatten(1).to(torch::kFloat);
}

EncoderImpl::EncoderImpl(ConvTrunk shared_trunk, int feature_dim) : trunk(std::move(shared_trunk)) {
  register_module("trunk", trunk);
  fc = register_module("fc", nn::Linear(trunk->flat_dim, feature_dim));
  ln = register_module("ln", nn::LayerNorm(nn::LayerNormOptions({feature_dim})));
}

torch::Tensor EncoderImpl::head(const torch::Tensor& conv_features) { return ln(fc(conv_features)); }

torch::Tensor EncoderImpl::forward(const torch::Tensor& obs_uint8) { return head(trunk(obs_uint8)); }

namespace {
// Two hidden layers, each Linear [+ LayerNorm] + ReLU, then the output Linear. Without LayerNorm the modules
// are numbered 0-4 as before, so earlier checkpoints load.
nn::Sequential mlp(int64_t in, int64_t hidden, int64_t out, bool layernorm = false) {
  nn::Sequential net;
  for (const int64_t width : {in, hidden}) {
    net->push_back(nn::Linear(width, hidden));
    if (layernorm) net->push_back(nn::LayerNorm(nn::LayerNormOptions({hidden})));
    net->push_back(nn::ReLU());
  }
  net->push_back(nn::Linear(hidden, out));
  return net;
}
}  // namespace

ActorImpl::ActorImpl(ConvTrunk shared_trunk, const NetworkShape& s) {
  encoder = register_module("encoder", Encoder(std::move(shared_trunk), s.feature_dim));
  mlp = register_module("mlp", dcuprl::mlp(s.feature_dim, s.hidden, 2 * s.action_dim));
}

ActorOutput ActorImpl::from_features(const torch::Tensor& conv_features, bool sample) {
  const auto chunks = mlp->forward(encoder->head(conv_features.detach())).chunk(2, -1);
  ActorOutput out;
  out.log_std = squash_log_std(chunks[1]);
  if (sample) {
    const torch::Tensor noise = torch::randn_like(chunks[0]);
    const torch::Tensor pi = chunks[0] + noise * out.log_std.exp();
    out.pi = torch::tanh(pi);
    out.log_pi = squash_log_prob(gaussian_log_prob(noise, out.log_std), out.pi);
  }
  out.mean = chunks[0];
  out.mu = torch::tanh(chunks[0]);
  return out;
}

ActorOutput ActorImpl::forward(const torch::Tensor& obs_uint8, bool sample) {
  return from_features(encoder->trunk(obs_uint8), sample);
}

std::vector<torch::Tensor> ActorImpl::own_parameters() {
  std::vector<torch::Tensor> p;
  for (auto& t : encoder->fc->parameters()) p.push_back(t);
  for (auto& t : encoder->ln->parameters()) p.push_back(t);
  for (auto& t : mlp->parameters()) p.push_back(t);
  return p;
}

CriticImpl::CriticImpl(ConvTrunk trunk, const NetworkShape& s) {
  encoder = register_module("encoder", Encoder(std::move(trunk), s.feature_dim));
  q1 = register_module("q1", mlp(s.feature_dim + s.action_dim, s.hidden, 1, s.critic_layernorm));
  q2 = register_module("q2", mlp(s.feature_dim + s.action_dim, s.hidden, 1, s.critic_layernorm));
}

std::pair<torch::Tensor, torch::Tensor> CriticImpl::q_of(const torch::Tensor& features, const torch::Tensor& action) {
  const torch::Tensor x = torch::cat({features, action}, 1);
  return {q1->forward(x), q2->forward(x)};
}

std::pair<torch::Tensor, torch::Tensor> CriticImpl::forward(const torch::Tensor& obs_uint8, const torch::Tensor& action) {
  return q_of(encoder->forward(obs_uint8), action);
}

void orthogonal_init(nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& m : module.modules(/*include_self=*/true)) {
    if (auto* linear = m->as<nn::Linear>()) {
      nn::init::orthogonal_(linear->weight);
      linear->bias.zero_();
    } else if (auto* norm = m->as<nn::LayerNorm>()) {  // as constructed; what a reset of the heads draws anew
      norm->weight.fill_(1);
      norm->bias.zero_();
    } else if (auto* conv = m->as<nn::Conv2d>()) {
      // Delta-orthogonal: an orthogonal matrix at the kernel centre, zeros elsewhere (ReLU gain).
      conv->weight.zero_();
      const int64_t mid = conv->weight.size(2) / 2;
      torch::Tensor centre = torch::empty({conv->weight.size(0), conv->weight.size(1)});
      nn::init::orthogonal_(centre, std::sqrt(2.0));
      conv->weight.select(3, mid).select(2, mid).copy_(centre);
      conv->bias.zero_();
    }
  }
}

void copy_parameters(nn::Module& from, nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto src = from.named_parameters(), dst = to.named_parameters();
  for (const auto& item : src) dst[item.key()].copy_(item.value());
  const auto src_b = from.named_buffers(), dst_b = to.named_buffers();
  for (const auto& item : src_b) dst_b[item.key()].copy_(item.value());
}

}  // namespace dcuprl
