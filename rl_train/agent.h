// One CURL-SAC agent (Algorithm 1's learner): actor, twin critics with Polyak targets, learned temperature
// and, when enabled, the CURL contrastive head; act() for batched inference, update() for one step of
// learning on a replay batch. LibTorch's headers stay out of this one (the update's private pieces name
// at::Tensor by a forward declaration only).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.h"
#include "depth_train/precision.h"
#include "rl_train/replay_buffer.h"

namespace at {
class Tensor;
}

namespace dcuprl {

struct AgentOptions {
  int in_channels = 3;  // frames x channels per frame
  int obs_size = 100;   // stored observation side
  int crop = 84;        // network input side
  int feature_dim = 50, hidden = 1024;
  bool critic_layernorm = false;  // rl.critic_layernorm: LayerNorm in the Q MLPs (NetworkShape)
  bool curl = true;
  double discount = 0.99, init_temperature = 0.1;
  double actor_lr = 1e-3, critic_lr = 1e-3, encoder_lr = 1e-3, alpha_lr = 1e-4;
  double actor_beta1 = 0.9, critic_beta1 = 0.9, alpha_beta1 = 0.5;
  // Every learning rate times 1 - (1 - lr_final_fraction) * min(1, update / lr_decay_updates): 1 keeps them
  // constant (CURL's, the paper's); below 1 they fall linearly to that fraction at update lr_decay_updates.
  double lr_final_fraction = 1.0;
  int64_t lr_decay_updates = 0;  // rl.lr_decay_updates; 0: the run's updates (the trainer sets them)
  double critic_tau = 0.01, encoder_tau = 0.05;
  double target_entropy = -2.0;  // -|A| (SAC's heuristic, CURL's): the temperature's target
  int actor_update_every = 2, target_update_every = 2, curl_update_every = 1;
  // > 0: a Polyak average of the actor (with its copy of the shared trunk), moved towards the live one by
  // this fraction after every update, acts whenever act() is deterministic (evaluations); sampling for
  // training stays the live actor's. 0 (CURL's, the paper's): the live actor acts everywhere.
  double policy_average_tau = 0;
  // > 0: after every update whose index is a multiple of it, the actor's MLP and the twin Q MLPs (the
  // target's copied from the fresh ones) are drawn anew and their Adam state cleared, while the conv trunk,
  // the encoder heads, the temperature and CURL stay (the primacy bias, Nikishin et al. 2022: resets of the
  // last layers). 0 (CURL's, the paper's): never.
  int64_t reset_every = 0;
  std::string device = "cpu";
  Precision precision = Precision::fp32;  // of the conv trunks (rl.precision; evaluate.precision in evaluations)
};

struct UpdateStats {
  double critic_loss = 0, actor_loss = 0, temperature_loss = 0, curl_loss = 0, alpha = 0, q_mean = 0;
  bool actor_updated = false, curl_updated = false;
  std::vector<double> mean_abs_td;  // per sample: (|q1 - y| + |q2 - y|) / 2
};

class Agent {
 public:
  // Parameters drawn from torch's generator seeded with `seed`.
  Agent(const AgentOptions& options, uint64_t seed);
  ~Agent();
  const AgentOptions& options() const { return opt_; }

  // obs [n, C, obs_size, obs_size] uint8 (centre-cropped inside) -> actions [n, 2] in [-1, 1].
  void act(const uint8_t* obs, int64_t n, bool deterministic, float* actions);
  // The live actor's Gaussian before the tanh, what act(..., false) samples from: mean and log_std [n, 2]
  // each, so that a caller can draw the noise from its own generator (evaluate's sampled actions).
  void act_gaussian(const uint8_t* obs, int64_t n, float* mean, float* log_std);
  // One update: crops from rng, sampling noise from torch's generator (seed it per step for resumability).
  UpdateStats update(const ReplayBatch& batch, int64_t step, Rng& rng);

  void save(const std::string& dir) const;  // networks, optimizers, temperature, CURL W
  void load(const std::string& dir);

 private:
  struct Impl;
  struct UpdateBatch;
  void update_critic(const UpdateBatch& batch, UpdateStats& stats);
  void update_actor_and_alpha(const at::Tensor& anchor_features, UpdateStats& stats);
  void soft_update_targets();
  void set_learning_rates(int64_t update);
  void update_curl(const at::Tensor& anchor_features, const at::Tensor& positive, UpdateStats& stats);
  void update_policy_average();
  void reset_heads();

  AgentOptions opt_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dcuprl
