#include "rl_train/agent.h"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "depth_train/adam_file.h"
#include "depth_train/torch_file.h"
#include "rl_train/crops.h"
#include "rl_train/networks.h"
#include "rl_train/sac_losses.h"

namespace fs = std::filesystem;

namespace dcuprl {

struct Agent::Impl {
  torch::Device device{torch::kCPU};
  Critic critic{nullptr}, critic_target{nullptr};
  Actor actor{nullptr};
  Actor actor_average{nullptr};  // AgentOptions::policy_average_tau > 0 only
  torch::Tensor log_alpha, curl_W;
  std::unique_ptr<torch::optim::Adam> actor_opt, critic_opt, alpha_opt, curl_opt;
  std::vector<torch::Tensor> q_params, q_target_params, enc_params, enc_target_params, actor_params, average_params;
  std::vector<uint8_t> crop_obs, crop_next, crop_pos, crop_act;

  torch::Tensor bytes(const std::vector<uint8_t>& v, int64_t n, int c, int side) const {
    return torch::from_blob(const_cast<uint8_t*>(v.data()), {n, c, side, side}, torch::kByte).to(device);
  }
  // The acting crop of obs through `actor`, sampling or not: what act and act_gaussian share.
  ActorOutput act_on(Actor& actor_to_run, const AgentOptions& opt, const uint8_t* obs, int64_t n, bool sample) {
    center_crop(obs, n, opt.in_channels, opt.obs_size, opt.crop, crop_act);
    return actor_to_run->forward(bytes(crop_act, n, opt.in_channels, opt.crop), sample);
  }
  torch::Tensor floats(const std::vector<float>& v, int64_t n, int64_t k) const {
    return torch::from_blob(const_cast<float*>(v.data()), {n, k}, torch::kFloat).to(device);
  }
};

namespace {
std::vector<torch::Tensor> params_of(torch::nn::Module& m) { return m.parameters(); }
std::vector<torch::Tensor> cat_params(std::vector<torch::Tensor> a, const std::vector<torch::Tensor>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

Agent::Agent(const AgentOptions& o, uint64_t seed) : opt_(o), impl_(std::make_unique<Impl>()) {
  if (o.crop > o.obs_size || o.crop < 15) throw InputError("rl.crop must be in [15, obs_size]");
  Impl& m = *impl_;
  m.device = torch::Device(o.device == "cuda" ? torch::kCUDA : torch::kCPU);
  torch::manual_seed(seed);
  NetworkShape shape;
  shape.in_channels = o.in_channels;
  shape.crop = o.crop;
  shape.feature_dim = o.feature_dim;
  shape.hidden = o.hidden;
  shape.critic_layernorm = o.critic_layernorm;
  // The actor's conv trunk is the critic's (CURL ties them); the target critic has its own copy.
  ConvTrunk trunk(o.in_channels, o.crop);
  trunk->precision = o.precision;
  m.actor = Actor(trunk, shape);
  m.critic = Critic(trunk, shape);
  orthogonal_init(*m.actor);
  orthogonal_init(*m.critic);
  ConvTrunk target_trunk(o.in_channels, o.crop);
  target_trunk->precision = o.precision;
  m.critic_target = Critic(target_trunk, shape);
  copy_parameters(*m.critic, *m.critic_target);
  m.actor->to(m.device);
  m.critic->to(m.device);
  m.critic_target->to(m.device);
  m.log_alpha = torch::full({}, std::log(o.init_temperature), torch::TensorOptions().device(m.device)).set_requires_grad(true);
  m.curl_W = torch::rand({o.feature_dim, o.feature_dim}, torch::TensorOptions().device(m.device)).set_requires_grad(true);

  using torch::optim::Adam;
  using torch::optim::AdamOptions;
  m.actor_opt = std::make_unique<Adam>(m.actor->own_parameters(), AdamOptions(o.actor_lr).betas({o.actor_beta1, 0.999}));
  m.critic_opt = std::make_unique<Adam>(m.critic->parameters(), AdamOptions(o.critic_lr).betas({o.critic_beta1, 0.999}));
  m.alpha_opt = std::make_unique<Adam>(std::vector<torch::Tensor>{m.log_alpha}, AdamOptions(o.alpha_lr).betas({o.alpha_beta1, 0.999}));
  // One optimizer over W and the critic's encoder, stepped once per CURL update. The reference (CURL's
  // curl_sac.py) steps both an encoder optimizer and a CPC optimizer that also holds the encoder, so its
  // encoder takes two Adam steps per CURL loss: a known bug we do not copy.
  m.curl_opt = std::make_unique<Adam>(cat_params({m.curl_W}, m.critic->encoder->parameters()), AdamOptions(o.encoder_lr));
  m.q_params = cat_params(params_of(*m.critic->q1), params_of(*m.critic->q2));
  m.q_target_params = cat_params(params_of(*m.critic_target->q1), params_of(*m.critic_target->q2));
  m.enc_params = m.critic->encoder->parameters();
  m.enc_target_params = m.critic_target->encoder->parameters();
  if (o.policy_average_tau > 0) {
    // Its layers' default initialisation would draw from torch's generator: restored, so that a run with the
    // average trains bit for bit as one without.
    at::Generator generator = at::globalContext().defaultGenerator(torch::kCPU);
    const at::Tensor generator_state = generator.get_state();
    ConvTrunk average_trunk(o.in_channels, o.crop);  // its own copy: the average follows the trunk's updates too
    average_trunk->precision = o.precision;
    m.actor_average = Actor(average_trunk, shape);
    generator.set_state(generator_state);
    copy_parameters(*m.actor, *m.actor_average);
    m.actor_average->to(m.device);
    m.actor_params = m.actor->parameters();
    m.average_params = m.actor_average->parameters();
  }
}

Agent::~Agent() = default;

void Agent::act(const uint8_t* obs, int64_t n, bool deterministic, float* actions) {
  Impl& m = *impl_;
  torch::NoGradGuard no_grad;
  Actor& actor = deterministic && m.actor_average ? m.actor_average : m.actor;
  const ActorOutput out = m.act_on(actor, opt_, obs, n, !deterministic);
  const torch::Tensor a = (deterministic ? out.mu : out.pi).to(torch::kCPU).contiguous();
  std::copy(a.data_ptr<float>(), a.data_ptr<float>() + 2 * n, actions);
}

void Agent::act_gaussian(const uint8_t* obs, int64_t n, float* mean, float* log_std) {
  Impl& m = *impl_;
  torch::NoGradGuard no_grad;
  const ActorOutput out = m.act_on(m.actor, opt_, obs, n, false);
  const torch::Tensor mu = out.mean.to(torch::kCPU).contiguous(), ls = out.log_std.to(torch::kCPU).contiguous();
  std::copy(mu.data_ptr<float>(), mu.data_ptr<float>() + 2 * n, mean);
  std::copy(ls.data_ptr<float>(), ls.data_ptr<float>() + 2 * n, log_std);
}

// A replay batch on the device: the crops and the transition's tensors the update's pieces take.
struct Agent::UpdateBatch {
  torch::Tensor obs, next_obs, positive, action, reward, not_done, weight;  // crops: anchor, next, CURL positive
};

void Agent::update_critic(const UpdateBatch& b, UpdateStats& stats) {
  Impl& m = *impl_;
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    const ActorOutput next = m.actor->forward(b.next_obs);
    const auto [tq1, tq2] = m.critic_target->forward(b.next_obs, next.pi);
    target = critic_target(b.reward, b.not_done, opt_.discount, tq1, tq2, m.log_alpha.exp(), next.log_pi);
  }
  const auto [q1, q2] = m.critic->forward(b.obs, b.action);
  const torch::Tensor loss = critic_loss(q1, q2, target, b.weight);
  m.critic_opt->zero_grad();
  loss.backward();
  m.critic_opt->step();
  torch::NoGradGuard no_grad;
  const torch::Tensor td = (((q1 - target).abs() + (q2 - target).abs()) / 2).to(torch::kDouble).to(torch::kCPU).contiguous();
  stats.mean_abs_td.assign(td.data_ptr<double>(), td.data_ptr<double>() + td.numel());
  stats.q_mean = q1.mean().item<double>();
  stats.critic_loss = loss.item<double>();
}

void Agent::update_actor_and_alpha(const torch::Tensor& anchor_features, UpdateStats& stats) {
  Impl& m = *impl_;
  const ActorOutput out = m.actor->from_features(anchor_features);
  const auto [q1, q2] = m.critic->q_of(m.critic->encoder->head(anchor_features.detach()), out.pi);
  const torch::Tensor a_loss = actor_loss(m.log_alpha.exp(), out.log_pi, q1, q2);
  m.actor_opt->zero_grad();
  a_loss.backward();
  m.actor_opt->step();
  const torch::Tensor t_loss = temperature_loss(m.log_alpha, out.log_pi, opt_.target_entropy);
  m.alpha_opt->zero_grad();
  t_loss.backward();
  m.alpha_opt->step();
  stats.actor_loss = a_loss.item<double>();
  stats.temperature_loss = t_loss.item<double>();
  stats.actor_updated = true;
}

void Agent::soft_update_targets() {
  Impl& m = *impl_;
  polyak_update(m.q_params, m.q_target_params, opt_.critic_tau);
  polyak_update(m.enc_params, m.enc_target_params, opt_.encoder_tau);
}

void Agent::update_curl(const torch::Tensor& anchor_features, const torch::Tensor& positive, UpdateStats& stats) {
  Impl& m = *impl_;
  torch::Tensor z_pos;
  {
    torch::NoGradGuard no_grad;
    z_pos = m.critic_target->encoder->forward(positive);  // the key encoder: the momentum (target) one
  }
  const torch::Tensor z_anchor = m.critic->encoder->head(anchor_features);
  const torch::Tensor loss = curl_loss(z_anchor, z_pos, m.curl_W);
  m.curl_opt->zero_grad();
  loss.backward();
  m.curl_opt->step();
  stats.curl_loss = loss.item<double>();
  stats.curl_updated = true;
}

// The trainer seeds torch's generator before each update, so the fresh draws are the same in a resumed run.
void Agent::reset_heads() {
  Impl& m = *impl_;
  orthogonal_init(*m.actor->mlp);
  orthogonal_init(*m.critic->q1);
  orthogonal_init(*m.critic->q2);
  copy_parameters(*m.critic->q1, *m.critic_target->q1);
  copy_parameters(*m.critic->q2, *m.critic_target->q2);
  // LibTorch keys an optimizer's per-parameter state by the tensor's address (adam_file.h).
  for (const torch::Tensor& p : cat_params(params_of(*m.actor->mlp), m.q_params)) {
    const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
    m.actor_opt->state().erase(key);
    m.critic_opt->state().erase(key);
  }
}

void Agent::update_policy_average() {
  Impl& m = *impl_;
  polyak_update(m.actor_params, m.average_params, opt_.policy_average_tau);
}

// The linear decay of AgentOptions, a function of the update's index alone (a resumed run goes on exactly).
void Agent::set_learning_rates(int64_t step) {
  Impl& m = *impl_;
  const double progress = std::min(1.0, static_cast<double>(step) / static_cast<double>(std::max<int64_t>(1, opt_.lr_decay_updates)));
  const double factor = 1.0 - (1.0 - opt_.lr_final_fraction) * progress;
  const std::pair<torch::optim::Adam*, double> optimizers[] = {
      {m.actor_opt.get(), opt_.actor_lr}, {m.critic_opt.get(), opt_.critic_lr},
      {m.alpha_opt.get(), opt_.alpha_lr}, {m.curl_opt.get(), opt_.encoder_lr}};
  for (const auto& [optimizer, lr] : optimizers) {
    for (auto& group : optimizer->param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr * factor);
  }
}

// The update in curl_sac.py's order: critic, actor and temperature (every actor_update_every), Polyak
// targets (every target_update_every), CURL (every curl_update_every); each piece writes its part of the stats.
UpdateStats Agent::update(const ReplayBatch& batch, int64_t step, Rng& rng) {
  Impl& m = *impl_;
  if (opt_.lr_final_fraction != 1.0) set_learning_rates(step);
  const int64_t B = batch.size;
  const int C = opt_.in_channels, S = opt_.obs_size, c = opt_.crop;
  random_crop(batch.obs.data(), B, C, S, c, rng, m.crop_obs);        // anchor = the critic's crop
  random_crop(batch.next_obs.data(), B, C, S, c, rng, m.crop_next);
  if (opt_.curl) random_crop(batch.obs.data(), B, C, S, c, rng, m.crop_pos);  // an independent crop
  UpdateBatch b;
  b.obs = m.bytes(m.crop_obs, B, C, c);
  b.next_obs = m.bytes(m.crop_next, B, C, c);
  if (opt_.curl) b.positive = m.bytes(m.crop_pos, B, C, c);
  b.action = m.floats(batch.action, B, 2);
  b.reward = m.floats(batch.reward, B, 1);
  b.not_done = m.floats(batch.not_done, B, 1);
  b.weight = m.floats(batch.weight, B, 1);
  UpdateStats stats;

  update_critic(b, stats);
  // One trunk pass on the anchor after the critic step, shared by the actor step (detached; the actor
  // step does not change the trunk) and the CURL anchor (with gradient): the faithful order, one pass less.
  const bool do_actor = step % opt_.actor_update_every == 0;
  const bool do_curl = opt_.curl && step % opt_.curl_update_every == 0;
  torch::Tensor anchor_features;
  if (do_curl) {
    anchor_features = m.critic->encoder->trunk(b.obs);
  } else if (do_actor) {
    torch::NoGradGuard no_grad;
    anchor_features = m.critic->encoder->trunk(b.obs);
  }
  if (do_actor) update_actor_and_alpha(anchor_features, stats);
  if (step % opt_.target_update_every == 0) soft_update_targets();
  if (do_curl) update_curl(anchor_features, b.positive, stats);
  if (m.actor_average) update_policy_average();
  if (opt_.reset_every > 0 && step > 0 && step % opt_.reset_every == 0) reset_heads();
  stats.alpha = m.log_alpha.exp().item<double>();
  return stats;
}

void Agent::save(const std::string& dir) const {
  fs::create_directories(dir);
  const Impl& m = *impl_;
  const fs::path d(dir);
  save_torch_file(m.actor, (d / "actor.pt").string());
  save_torch_file(m.critic, (d / "critic.pt").string());
  save_torch_file(m.critic_target, (d / "critic_target.pt").string());
  if (m.actor_average) save_torch_file(m.actor_average, (d / "actor_average.pt").string());
  save_torch_file(std::vector<torch::Tensor>{m.log_alpha, m.curl_W}, (d / "scalars.pt").string());
  save_adam(*m.actor_opt, (d / "actor_opt.pt").string());
  save_adam(*m.critic_opt, (d / "critic_opt.pt").string());
  save_adam(*m.alpha_opt, (d / "alpha_opt.pt").string());
  save_adam(*m.curl_opt, (d / "curl_opt.pt").string());
}

void Agent::load(const std::string& dir) {
  Impl& m = *impl_;
  auto path = [&](const char* name) {
    const fs::path p = fs::path(dir) / name;
    if (!fs::exists(p)) throw InputError(p.string() + ": missing from the agent checkpoint");
    return p.string();
  };
  try {
    torch::load(m.critic, path("critic.pt"), m.device);
    torch::load(m.actor, path("actor.pt"), m.device);  // its trunk is the critic's: same values
    torch::load(m.critic_target, path("critic_target.pt"), m.device);
    if (m.actor_average) torch::load(m.actor_average, path("actor_average.pt"), m.device);
    std::vector<torch::Tensor> scalars;
    torch::load(scalars, path("scalars.pt"), m.device);
    torch::NoGradGuard no_grad;
    if (scalars.size() != 2 || !scalars[1].sizes().equals(m.curl_W.sizes())) throw InputError(dir + ": scalars.pt: wrong shapes");
    m.log_alpha.copy_(scalars[0]);
    m.curl_W.copy_(scalars[1]);
  } catch (const c10::Error& e) {
    throw InputError(dir + ": agent networks do not match this configuration (in_channels, crop, sizes): " +
                     std::string(e.what_without_backtrace()).substr(0, 300));
  }
  load_adam(*m.actor_opt, path("actor_opt.pt"), m.device);
  load_adam(*m.critic_opt, path("critic_opt.pt"), m.device);
  load_adam(*m.alpha_opt, path("alpha_opt.pt"), m.device);
  load_adam(*m.curl_opt, path("curl_opt.pt"), m.device);
}

}  // namespace dcuprl
