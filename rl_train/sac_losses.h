// The arithmetic of CURL-SAC's updates as pure functions on tensors, so each is tested against hand
// computation: the tanh-squashed Gaussian log-probability, the critic's bootstrapped target (time-limit
// ends bootstrap, crashes do not: not_done), the importance-weighted twin-critic loss, the actor and
// temperature losses, CURL's bilinear InfoNCE, and Polyak averaging.
#pragma once
#include <torch/torch.h>

#include <vector>

namespace dcuprl {

constexpr double kLogStdMin = -10.0, kLogStdMax = 2.0;

// raw in (-inf, inf) -> [kLogStdMin, kLogStdMax] through tanh.
torch::Tensor squash_log_std(const torch::Tensor& raw);
// log N(noise; 0, 1) - sum log_std, summed over the action dimension -> [B, 1].
torch::Tensor gaussian_log_prob(const torch::Tensor& noise, const torch::Tensor& log_std);
// log_pi of tanh(pi) given log_pi of pi: minus sum log(relu(1 - tanh(pi)^2) + 1e-6).
torch::Tensor squash_log_prob(const torch::Tensor& log_pi, const torch::Tensor& squashed_pi);

// y = r + not_done * discount * (min(q1', q2') - alpha * log_pi'), all [B, 1], no gradient.
torch::Tensor critic_target(const torch::Tensor& reward, const torch::Tensor& not_done, double discount,
                            const torch::Tensor& next_q1, const torch::Tensor& next_q2, const torch::Tensor& alpha,
                            const torch::Tensor& next_log_pi);
// mean(w (q1 - y)^2) + mean(w (q2 - y)^2); w = 1 for uniform replay.
torch::Tensor critic_loss(const torch::Tensor& q1, const torch::Tensor& q2, const torch::Tensor& target,
                          const torch::Tensor& weight);
// mean(alpha * log_pi - min(q1, q2)), alpha without gradient.
torch::Tensor actor_loss(const torch::Tensor& alpha, const torch::Tensor& log_pi, const torch::Tensor& q1,
                         const torch::Tensor& q2);
// mean(alpha * (-log_pi - target_entropy)), log_pi without gradient; alpha = exp(log_alpha).
torch::Tensor temperature_loss(const torch::Tensor& log_alpha, const torch::Tensor& log_pi, double target_entropy);
// logits = z_anchor W z_positive^T minus each row's max; cross-entropy with labels 0..B-1.
torch::Tensor curl_loss(const torch::Tensor& z_anchor, const torch::Tensor& z_positive, const torch::Tensor& W);
// target <- tau * source + (1 - tau) * target, in place, no gradient.
void polyak_update(const std::vector<torch::Tensor>& source, const std::vector<torch::Tensor>& target, double tau);

}  // namespace dcuprl
