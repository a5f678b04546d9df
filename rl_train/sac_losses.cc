#include "rl_train/sac_losses.h"

#include <cmath>
#include <stdexcept>

namespace dcuprl {

torch::Tensor squash_log_std(const torch::Tensor& raw) {
  return kLogStdMin + 0.5 * (kLogStdMax - kLogStdMin) * (torch::tanh(raw) + 1);
}

torch::Tensor gaussian_log_prob(const torch::Tensor& noise, const torch::Tensor& log_std) {
  const double dim = static_cast<double>(noise.size(-1));
  return (-0.5 * noise.pow(2) - log_std).sum(-1, true) - 0.5 * std::log(2 * M_PI) * dim;
}

torch::Tensor squash_log_prob(const torch::Tensor& log_pi, const torch::Tensor& squashed_pi) {
  return log_pi - torch::log(torch::relu(1 - squashed_pi.pow(2)) + 1e-6).sum(-1, true);
}

torch::Tensor critic_target(const torch::Tensor& reward, const torch::Tensor& not_done, double discount,
                            const torch::Tensor& next_q1, const torch::Tensor& next_q2, const torch::Tensor& alpha,
                            const torch::Tensor& next_log_pi) {
  torch::NoGradGuard no_grad;
  const torch::Tensor v = torch::min(next_q1, next_q2) - alpha.detach() * next_log_pi;
  return reward + not_done * discount * v;
}

torch::Tensor critic_loss(const torch::Tensor& q1, const torch::Tensor& q2, const torch::Tensor& target,
                          const torch::Tensor& weight) {
  return (weight * (q1 - target).pow(2)).mean() + (weight * (q2 - target).pow(2)).mean();
}

torch::Tensor actor_loss(const torch::Tensor& alpha, const torch::Tensor& log_pi, const torch::Tensor& q1,
                         const torch::Tensor& q2) {
  return (alpha.detach() * log_pi - torch::min(q1, q2)).mean();
}

torch::Tensor temperature_loss(const torch::Tensor& log_alpha, const torch::Tensor& log_pi, double target_entropy) {
  return (log_alpha.exp() * (-log_pi - target_entropy).detach()).mean();
}

torch::Tensor curl_loss(const torch::Tensor& z_anchor, const torch::Tensor& z_positive, const torch::Tensor& W) {
  torch::Tensor logits = torch::matmul(z_anchor, torch::matmul(W, z_positive.t()));
  logits = logits - std::get<0>(logits.max(1, true));
  const torch::Tensor labels = torch::arange(logits.size(0), torch::TensorOptions().dtype(torch::kLong).device(logits.device()));
  return torch::nn::functional::cross_entropy(logits, labels);
}

void polyak_update(const std::vector<torch::Tensor>& source, const std::vector<torch::Tensor>& target, double tau) {
  if (source.size() != target.size()) throw std::logic_error("polyak_update: parameter lists differ");
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < source.size(); ++i) target[i].mul_(1 - tau).add_(source[i], tau);
}

}  // namespace dcuprl
