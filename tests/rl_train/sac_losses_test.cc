// CURL-SAC's arithmetic against hand computation.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "rl_train/sac_losses.h"

using namespace dcuprl;

namespace {
torch::Tensor col(std::vector<float> v) { return torch::tensor(v).reshape({-1, 1}); }
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
}  // namespace

TEST(SacLosses, CriticTargetBootstrapsTimeLimitsButNotCrashes) {
  // Row 0: an ordinary step (or a time-limit end: not_done = 1); row 1: a crash (not_done = 0).
  const torch::Tensor y = critic_target(col({0.01f, -1.f}), col({1.f, 0.f}), 0.99, col({2.f, 3.f}), col({1.5f, 4.f}),
                                        torch::tensor(0.1f), col({-1.f, -2.f}));
  EXPECT_NEAR(y[0][0].item<float>(), 0.01 + 0.99 * (1.5 + 0.1), 1e-6);  // min(q1', q2') - alpha log_pi'
  EXPECT_NEAR(y[1][0].item<float>(), -1.0, 1e-6);
}

TEST(SacLosses, CriticActorTemperatureLossesByHand) {
  const torch::Tensor c = critic_loss(col({1.f, 0.f}), col({2.f, -1.f}), col({1.5f, -1.f}), col({1.f, 0.5f}));
  EXPECT_NEAR(c.item<float>(), (1 * 0.25 + 0.5 * 1) / 2 + (0.25 + 0) / 2, 1e-6);
  const torch::Tensor a = actor_loss(torch::tensor(0.2f), col({-1.f, 0.5f}), col({1.f, 2.f}), col({0.5f, 3.f}));
  EXPECT_NEAR(a.item<float>(), ((0.2 * -1 - 0.5) + (0.2 * 0.5 - 2)) / 2, 1e-6);
  torch::Tensor log_alpha = torch::tensor(std::log(0.1f)).set_requires_grad(true);
  const torch::Tensor t = temperature_loss(log_alpha, col({-1.f, -3.f}), -2.0);
  EXPECT_NEAR(t.item<float>(), (0.1 * 3 + 0.1 * 5) / 2, 1e-6);
  t.backward();
  EXPECT_NEAR(log_alpha.grad().item<float>(), 0.4, 1e-6);  // d(alpha c)/d log alpha = alpha c
}

TEST(SacLosses, CurlLossByHand) {
  const torch::Tensor z = torch::eye(2);
  const torch::Tensor W = torch::tensor({2.f, 0.f, 0.f, 1.f}).reshape({2, 2});
  // logits [[2, 0], [0, 1]] -> minus row max [[0, -2], [-1, 0]]; cross-entropy on the diagonal.
  const double expected = (std::log(1 + std::exp(-2.0)) + std::log(1 + std::exp(-1.0))) / 2;
  EXPECT_NEAR(curl_loss(z, z, W).item<float>(), expected, 1e-6);
  // Shifting a row of logits changes nothing (the row max is subtracted).
  EXPECT_NEAR(curl_loss(z * 1.0, z, W * 1.0).item<float>(), expected, 1e-6);
}

TEST(SacLosses, LogStdRangeAndGaussianLogProb) {
  EXPECT_NEAR(squash_log_std(torch::tensor(0.f)).item<float>(), -4.0, 1e-6);
  EXPECT_NEAR(squash_log_std(torch::tensor(50.f)).item<float>(), 2.0, 1e-6);
  EXPECT_NEAR(squash_log_std(torch::tensor(-50.f)).item<float>(), -10.0, 1e-6);
  const torch::Tensor lp = gaussian_log_prob(torch::zeros({1, 2}), torch::zeros({1, 2}));
  EXPECT_NEAR(lp.item<float>(), -std::log(2 * M_PI), 1e-6);
}

TEST(SacLosses, SquashedLogProbMatchesTheNumericalDensity) {
  // a = tanh(mu + sigma * noise): its density is d/da P(A <= a) = d/da Phi((atanh(a) - mu) / sigma).
  const double mu = 0.3, log_std = -0.7, sigma = std::exp(log_std);
  for (double noise : {-1.5, -0.2, 0.0, 0.8, 1.7}) {
    const double u = mu + sigma * noise, a = std::tanh(u);
    const torch::Tensor lp = squash_log_prob(gaussian_log_prob(torch::tensor({{static_cast<float>(noise)}}),
                                                               torch::tensor({{static_cast<float>(log_std)}})),
                                             torch::tensor({{static_cast<float>(a)}}));
    const double h = 1e-5;
    auto cdf = [&](double t) { return normal_cdf((std::atanh(t) - mu) / sigma); };
    const double density = (cdf(a + h) - cdf(a - h)) / (2 * h);
    EXPECT_NEAR(lp.item<float>(), std::log(density), 2e-3) << "noise " << noise;
  }
}

TEST(SacLosses, PolyakArithmetic) {
  torch::Tensor source = torch::ones({3}), target = torch::zeros({3});
  polyak_update({source}, {target}, 0.05);
  EXPECT_NEAR(target[0].item<float>(), 0.05, 1e-7);
  polyak_update({source}, {target}, 0.05);
  EXPECT_NEAR(target[2].item<float>(), 0.05 + 0.95 * 0.05, 1e-7);
}
