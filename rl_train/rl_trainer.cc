#include "rl_train/rl_trainer.h"

#include <ATen/Parallel.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "collect/vector_env.h"
#include "collect/world.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/phase_clock.h"
#include "core/progress.h"
#include "core/registry.h"
#include "core/rng.h"
#include "core/signals.h"
#include "core/step_csv.h"
#include "core/tensorboard_events.h"
#include "core/threads.h"
#include "depth_train/depth_model.h"
#include "rl_train/agent_checkpoint.h"
#include "rl_train/episode_runner.h"
#include "rl_train/observation_source.h"
#include "rl_train/training_log.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dcuprl {

MethodSpec method_spec(const std::string& name) {
  if (name == "depth_cuprl") return {name, false, true, true};
  if (name == "curl_depth") return {name, false, true, false};
  if (name == "curl_rgb") return {name, true, true, false};
  if (name == "sac_cnn_prio") return {name, false, false, true};
  throw InputError("--method " + name + ": expected depth_cuprl, curl_depth, curl_rgb or sac_cnn_prio");
}

RlSettings read_rl_settings(const Config& c, const std::string& method) {
  RlSettings s;
  s.method = method_spec(method);
  s.steps = c.get_in_range<int64_t>("rl.steps", s.steps, 1, 1e9);
  s.batch_size = c.get_in_range<int>("rl.batch_size", s.batch_size, 1, 65536);
  s.init_random_steps = c.get_in_range<int64_t>("rl.init_random_steps", s.init_random_steps, 0, 1e9);
  s.updates_per_step = c.get_in_range<int>("rl.updates_per_step", s.updates_per_step, 0, 1000);
  s.eval_every = c.get_in_range<int64_t>("rl.eval_every", s.eval_every, 1, 1e9);
  s.eval_episodes = c.get_in_range<int>("rl.eval_episodes", s.eval_episodes, 1, 1e6);
  const std::string best_by = c.get<std::string>("rl.best_by", "mean_return");
  if (best_by == "mean_return") {
    s.best_by = BestBy::mean_return;
  } else if (best_by == "moving_success") {
    s.best_by = BestBy::moving_success;
  } else {
    throw InputError(c.origin_of("rl.best_by") + ": rl.best_by: expected mean_return or moving_success, found '" + best_by + "'");
  }
  s.max_episode_steps = c.get_in_range<int64_t>("rl.max_episode_steps", s.max_episode_steps, 0, 1e7);  // 0: the world's
  s.checkpoint_every = c.get_in_range<int64_t>("rl.checkpoint_every", s.checkpoint_every, 1, 1e9);
  s.action_repeat = c.get_in_range<int>("rl.action_repeat", s.action_repeat, 1, 1000);
  AgentOptions& a = s.agent;
  a.obs_size = c.get_in_range<int>("rl.obs_size", a.obs_size, 15, 1024);
  a.crop = c.get_in_range<int>("rl.crop", a.crop, 15, 1024);
  a.feature_dim = c.get_in_range<int>("rl.feature_dim", a.feature_dim, 1, 1e5);
  a.hidden = c.get_in_range<int>("rl.hidden", a.hidden, 1, 1e5);
  a.critic_layernorm = c.get<bool>("rl.critic_layernorm", a.critic_layernorm);  // paper (CURL): none
  // rl.discount is per control period (the paper's 0.99 a 0.2 s step); a decision held for k periods is
  // discounted by discount^k, so the horizon in seconds, and the balance of a crash against the alive
  // reward it ends, stay the paper's whatever the action repeat.
  a.discount = std::pow(c.get_in_range<double>("rl.discount", a.discount, 0, 1, true), s.action_repeat);
  a.init_temperature = c.get_in_range<double>("rl.init_temperature", a.init_temperature, 0, 1e3, true);
  a.actor_lr = c.get_in_range<double>("rl.actor_lr", a.actor_lr, 0, 1e30, true);  // up to absurd: divergence is tested
  a.critic_lr = c.get_in_range<double>("rl.critic_lr", a.critic_lr, 0, 1e30, true);
  a.encoder_lr = c.get_in_range<double>("rl.encoder_lr", a.encoder_lr, 0, 1e30, true);
  a.alpha_lr = c.get_in_range<double>("rl.alpha_lr", a.alpha_lr, 0, 1e30, true);
  a.lr_final_fraction = c.get_in_range<double>("rl.lr_final_fraction", a.lr_final_fraction, 0, 1);
  a.lr_decay_updates = c.get_in_range<int64_t>("rl.lr_decay_updates", a.lr_decay_updates, 0, 1e12);
  a.critic_tau = c.get_in_range<double>("rl.critic_tau", a.critic_tau, 0, 1, true);
  a.encoder_tau = c.get_in_range<double>("rl.encoder_tau", a.encoder_tau, 0, 1, true);
  a.actor_update_every = c.get_in_range<int>("rl.actor_update_every", a.actor_update_every, 1, 1e6);
  a.target_update_every = c.get_in_range<int>("rl.target_update_every", a.target_update_every, 1, 1e6);
  a.curl_update_every = c.get_in_range<int>("rl.curl_update_every", a.curl_update_every, 1, 1e6);
  a.policy_average_tau = c.get_in_range<double>("rl.policy_average_tau", a.policy_average_tau, 0, 1);
  a.reset_every = c.get_in_range<int64_t>("rl.reset_every", a.reset_every, 0, 1e12);  // paper (CURL): 0, never
  a.target_entropy = c.get_in_range<double>("rl.target_entropy", a.target_entropy, -100, 100);  // paper (CURL): -|A| = -2
  a.curl = s.method.curl;
  a.precision = read_precision(c, "rl.precision");
  s.depth_graph = read_depth_graph(c);
  s.reward_edit = profile_reward_edit(c);
  ReplayOptions& r = s.replay;
  r.capacity = c.get_in_range<int64_t>("rl.replay_capacity", r.capacity, 10, 1e9);
  r.alpha = c.get_in_range<double>("rl.per.alpha", r.alpha, 0, 1);
  r.beta_start = c.get_in_range<double>("rl.per.beta_start", r.beta_start, 0, 1);
  r.beta_end = c.get_in_range<double>("rl.per.beta_end", r.beta_end, 0, 1);
  r.beta_samplings = c.get_in_range<int64_t>("rl.per.beta_samplings", 0, 0, 1e12);  // 0: the run's updates (replay_options_for_run)
  r.epsilon = c.get_in_range<double>("rl.per.epsilon", r.epsilon, 0, 1, true);
  r.prioritized = s.method.prioritized;
  r.n_step = c.get_in_range<int>("rl.n_step", r.n_step, 1, 1000);  // paper: 1
  r.discount = a.discount;
  r.frame_size = a.obs_size;
  r.frame_channels = s.method.rgb ? 3 : 1;
  r.stack = s.stack;
  a.in_channels = s.stack * r.frame_channels;
  if (a.crop > a.obs_size) {
    throw InputError(c.origin_of("rl.crop") + ": rl.crop: must be at most rl.obs_size (" + std::to_string(a.obs_size) +
                     "), found " + std::to_string(a.crop));
  }
  return s;
}

ReplayOptions replay_options_for_run(const RlSettings& s) {
  ReplayOptions r = s.replay;
  if (r.beta_samplings < 0) throw InputError("rl.per.beta_samplings must be >= 0 (0: the run's updates)");
  // PER's beta reaches beta_end at the run's last update, whatever the run's length (Schaul et al. anneal
  // over the whole training), unless the config fixes the count.
  if (r.beta_samplings == 0) r.beta_samplings = run_updates(s);
  return r;
}

std::vector<uint64_t> validation_episode_seeds(uint64_t training_seed, int episodes) {
  std::vector<uint64_t> seeds;
  for (int k = 0; k < episodes; ++k) seeds.push_back(derive_seed(training_seed, "rl.eval_episode", static_cast<uint64_t>(k)));
  return seeds;
}

bool better_evaluation(BestBy by, const EvalPoint& e, const EvalPoint& best) {
  if (by == BestBy::moving_success && e.moving_successes != best.moving_successes) return e.moving_successes > best.moving_successes;
  return e.mean_return > best.mean_return;
}

int64_t run_updates(const RlSettings& s) {
  return std::max<int64_t>(1, (s.steps - s.init_random_steps) * std::max(1, s.updates_per_step));
}

namespace {

// Loss terms averaged between two evaluations.
struct LossMeans {
  double critic = 0, actor = 0, temperature = 0, curl = 0, alpha = 0, q = 0;
  int64_t n = 0, n_actor = 0, n_curl = 0;
  void add(const UpdateStats& u) {
    critic += u.critic_loss;
    q += u.q_mean;
    alpha = u.alpha;
    ++n;
    if (u.actor_updated) actor += u.actor_loss, temperature += u.temperature_loss, ++n_actor;
    if (u.curl_updated) curl += u.curl_loss, ++n_curl;
  }
  struct Means {
    double critic, actor, temperature, curl, alpha, q;
  };
  Means means() const {
    auto mean = [](double sum, int64_t k) { return k ? sum / static_cast<double>(k) : 0.0; };
    return {mean(critic, n), mean(actor, n_actor), mean(temperature, n_actor), mean(curl, n_curl), alpha, mean(q, n)};
  }
};

void to_json(json& j, const LossMeans& m) {
  j = json{{"critic", m.critic}, {"actor", m.actor}, {"temperature", m.temperature}, {"curl", m.curl},
           {"alpha", m.alpha},   {"q", m.q},         {"n", m.n},                     {"n_actor", m.n_actor},
           {"n_curl", m.n_curl}};
}

void from_json(const json& j, LossMeans& m) {
  m.critic = j.at("critic"), m.actor = j.at("actor"), m.temperature = j.at("temperature"), m.curl = j.at("curl");
  m.alpha = j.at("alpha"), m.q = j.at("q"), m.n = j.at("n"), m.n_actor = j.at("n_actor"), m.n_curl = j.at("n_curl");
}

struct TrainState {
  int64_t step = 0, updates = 0, episode = 0;
  bool episode_open = false;
  double episode_return = 0;
  std::vector<float> episode_actions;  // normalised actions of the open episode, to re-fly it on resume
  std::array<double, 3> pose{};        // x, y, yaw after the last step: checks the re-flown episode
  double best_eval = -1e300;  // the mean return of best/'s evaluation
  int best_moving = -1;       // and its moving successes (-1: none yet, or a checkpoint from before it was kept)
  // What the next eval.csv row averages since the last evaluation: a checkpoint between two evaluations
  // carries it, so that a resumed run writes the row an uninterrupted one would.
  LossMeans losses;
  double train_return_sum = 0;
  int train_episodes = 0;
};

json state_json(const TrainState& s) {
  return json{{"step", s.step},          {"updates", s.updates},
              {"episode", s.episode},    {"episode_open", s.episode_open},
              {"episode_return", s.episode_return}, {"episode_actions", s.episode_actions},
              {"pose", s.pose},          {"best_eval", s.best_eval}, {"best_moving", s.best_moving},
              {"losses", s.losses},      {"train_return_sum", s.train_return_sum},
              {"train_episodes", s.train_episodes}};
}

TrainState state_from(const json& j) {
  TrainState s;
  s.step = j.at("step");
  s.updates = j.at("updates");
  s.episode = j.at("episode");
  s.episode_open = j.at("episode_open");
  s.episode_return = j.at("episode_return");
  s.episode_actions = j.at("episode_actions").get<std::vector<float>>();
  s.pose = j.at("pose").get<std::array<double, 3>>();
  s.best_eval = j.at("best_eval");
  s.best_moving = j.value("best_moving", -1);
  if (j.contains("losses")) {  // older checkpoints start the row's averages afresh
    s.losses = j.at("losses").get<LossMeans>();
    s.train_return_sum = j.at("train_return_sum");
    s.train_episodes = j.at("train_episodes");
  }
  return s;
}

std::array<double, 3> pose_of(const EnvState& st) { return {st.vehicle.x, st.vehicle.y, st.vehicle.yaw}; }

// One run of Algorithm 1, in its order: act -> step -> store -> update -> evaluate -> checkpoint. Every
// random draw is derived from (seed, purpose, counter), so a run resumed from a checkpoint continues exactly.
// Keeps references to the settings and the request, which must outlive it.
class Trainer {
 public:
  Trainer(const RlSettings& s, const RlRequest& req, const std::string& config_json);
  // The state a resumed run continues from (none: a fresh run); re-flies the open episode.
  void resume();
  bool finished() const { return st_.step >= s_.steps; }
  const TrainState& state() const { return st_; }
  void open_run(const std::string& config_json);
  void train();

 private:
  void begin_episode();
  void choose_action(float action[2]);
  void step_and_store(const float action[2]);
  void end_episode(bool crashed, double path_length_m);
  void update();
  void evaluate();
  bool better_than_best(const TrainingEvaluation& e) const;
  void save_checkpoint();

  const RlSettings& s_;
  const RlRequest& req_;
  const fs::path out_, ckpt_, best_;
  const FrameKind kind_;
  std::shared_ptr<const World> world_;
  int64_t max_steps_;
  std::string model_path_;
  ObservationSource train_obs_, eval_obs_;
  VectorEnv env_, eval_env_;
  Agent agent_;
  ReplayBuffer replay_;
  AgentIdentity identity_;
  std::vector<uint64_t> eval_seeds_;
  std::vector<uint8_t> frame_, obs_;
  TrainState st_;
  std::unique_ptr<Registry> registry_;
  int64_t run_id_ = 0;
  std::unique_ptr<TrainingLog> log_;
  std::unique_ptr<Progress> progress_;
  PhaseClock clock_;  // where train()'s wall time goes (observations: the depth network's), logged at its end
};

AgentOptions agent_options(const RlSettings& s, const RlRequest& req) {
  AgentOptions o = s.agent;
  o.device = req.device;
  // Like PER's beta, a decay reaches its end at the run's last update unless the config fixes the count.
  if (o.lr_decay_updates == 0) o.lr_decay_updates = run_updates(s);
  return o;
}

int64_t episode_limit(const RlSettings& s, const World& world) {
  return s.max_episode_steps > 0 ? std::min<int64_t>(s.max_episode_steps, world.spec().max_steps) : world.spec().max_steps;
}

Trainer::Trainer(const RlSettings& s, const RlRequest& req, const std::string& config_json)
    : s_(s),
      req_(req),
      out_(req.out),
      ckpt_(out_ / "checkpoint"),
      best_(out_ / "best"),
      kind_(agent_frame_kind(s.method, req.depth_source)),
      world_(World::load(req.world, s.reward_edit)),
      max_steps_(episode_limit(s, *world_)),
      model_path_(kind_ == FrameKind::predicted_depth ? req.depth_model : ""),
      train_obs_(kind_, model_path_, s.agent.obs_size, 1, req.device, s.agent.precision, s.depth_graph),
      eval_obs_(kind_, model_path_, s.agent.obs_size, s.eval_episodes, req.device, s.agent.precision, s.depth_graph),
      env_(world_, 1, thread_budget()),
      eval_env_(world_, s.eval_episodes, thread_budget()),
      agent_(agent_options(s, req), derive_seed(req.seed, "rl.init")),
      replay_(replay_options_for_run(s)) {
  env_.set_action_repeat(s.action_repeat);
  eval_env_.set_action_repeat(s.action_repeat);
  identity_.method = s.method.name;
  identity_.world = req.world;
  identity_.depth_source = req.depth_source;
  identity_.seed = req.seed;
  identity_.max_episode_steps = max_steps_;
  identity_.action_repeat = s.action_repeat;
  identity_.obs_size = s.agent.obs_size;
  identity_.crop = s.agent.crop;
  identity_.config_json = config_json;
  if (!model_path_.empty()) identity_.depth_model = model_path_, identity_.depth_model_sha256 = train_obs_.model()->sha256();
  eval_seeds_ = validation_episode_seeds(req.seed, s.eval_episodes);
  frame_.resize(train_obs_.frame_bytes());
  obs_.resize(replay_.stack_bytes());
}

void Trainer::resume() {
  if (!req_.resume || !fs::exists(ckpt_ / "state.json")) return;
  json train_state;
  const AgentIdentity saved = read_checkpoint_state(out_.string(), &train_state);
  if (saved.method != s_.method.name || saved.world != req_.world) {
    throw InputError(ckpt_.string() + ": this checkpoint is of method " + saved.method + " on " + saved.world + ", not " +
                     s_.method.name + " on " + req_.world);
  }
  st_ = state_from(train_state);
  agent_.load(ckpt_.string());
  replay_.load((ckpt_ / "replay.h5").string());
  spdlog::info("resuming {} at step {} ({} updates, replay {} transitions)", out_.string(), st_.step, st_.updates,
               replay_.transitions());
  if (finished() || !st_.episode_open) return;
  // Re-fly the open episode: the env is deterministic given its seed and actions.
  env_.reset({0}, {derive_seed(req_.seed, "rl.train_episode", static_cast<uint64_t>(st_.episode))}, max_steps_);
  for (size_t k = 0; k < st_.episode_actions.size() / 2; ++k) {
    env_.step({st_.episode_actions[2 * k], st_.episode_actions[2 * k + 1]});
  }
  if (pose_of(env_.state(0)) != st_.pose) {
    throw RunError(ckpt_.string() + ": re-flying the open episode did not reach the saved pose (different build or world?)");
  }
}

void Trainer::open_run(const std::string& config_json) {
  registry_ = std::make_unique<Registry>(req_.registry_path);
  json registry_config = json::parse(config_json);  // + what the report groups runs by
  registry_config["run"] = {{"method", s_.method.name}, {"world", req_.world}, {"seed", req_.seed},
                            {"depth_source", req_.depth_source}, {"depth_model", model_path_}};
  run_id_ = registry_->start_run("rl_train", out_.string(), registry_config.dump(), req_.resume, TORCH_VERSION, "");
  // What a killed run recorded after its checkpoint is recorded again from there (no duplicated metrics).
  if (req_.resume) registry_->remove_metrics_after(run_id_, st_.step);
  if (!model_path_.empty()) {
    registry_->add_input(run_id_, registry_->run_of_artifact(model_path_), model_path_, train_obs_.model()->sha256());
  }
  registry_->guard_run(run_id_, [&] { log_ = std::make_unique<TrainingLog>(out_.string(), st_.step, *registry_, run_id_); });
}

void Trainer::train() {
  progress_ = std::make_unique<Progress>("rl_train " + s_.method.name, static_cast<uint64_t>(s_.steps), "steps",
                                         static_cast<uint64_t>(st_.step));
  const int64_t first_step = st_.step;
  registry_->record_run(run_id_, [&] {
    while (st_.step < s_.steps) {
      float action[2];
      if (!st_.episode_open) begin_episode();
      clock_.time("acting", [&] { choose_action(action); });
      step_and_store(action);
      if (st_.step > s_.init_random_steps) clock_.time("updates", [&] { update(); });
      progress_->advance(1);
      if (st_.step % s_.eval_every == 0 || st_.step == s_.steps) clock_.time("evaluations", [&] { evaluate(); });
      if (st_.step % s_.checkpoint_every == 0 || st_.step == s_.steps || stop_requested()) {
        clock_.time("checkpoints", [&] { save_checkpoint(); });
      }
      throw_if_stop_requested("rl_train");
    }
    progress_->finish();
    spdlog::info("rl_train: wall time of this run's {} steps by phase: {}", s_.steps - first_step, clock_.summary());
    registry_->add_file_artifact(run_id_, "rl_state", (ckpt_ / "state.json").string());
  });
}

void Trainer::begin_episode() {
  clock_.time("env steps", [&] {
    env_.reset({0}, {derive_seed(req_.seed, "rl.train_episode", static_cast<uint64_t>(st_.episode))}, max_steps_);
  });
  clock_.time("observations", [&] { train_obs_.observe(env_, {0}, frame_.data()); });
  replay_.start_episode(frame_.data());
  st_.episode_open = true;
  st_.episode_return = 0;
  st_.episode_actions.clear();
}

// Uniform random actions for the first init_random_steps, then the stochastic policy on the latest stack.
void Trainer::choose_action(float action[2]) {
  if (st_.step < s_.init_random_steps) {
    Rng rng(derive_seed(req_.seed, "rl.random_action", static_cast<uint64_t>(st_.step)));
    action[0] = static_cast<float>(rng.uniform(-1, 1));
    action[1] = static_cast<float>(rng.uniform(-1, 1));
    return;
  }
  torch::manual_seed(derive_seed(req_.seed, "rl.act", static_cast<uint64_t>(st_.step)));
  replay_.latest_stack(obs_.data());
  agent_.act(obs_.data(), 1, false, action);
}

void Trainer::step_and_store(const float action[2]) {
  clock_.time("env steps", [&] { env_.step({action[0], action[1]}); });
  const EnvState& es = env_.state(0);
  const StepResult& r = env_.last_step(0);
  clock_.time("observations", [&] { train_obs_.observe(env_, {0}, frame_.data()); });
  replay_.add_step(action, static_cast<float>(r.reward), r.crashed, frame_.data());
  st_.episode_return += r.reward;
  st_.episode_actions.push_back(action[0]);
  st_.episode_actions.push_back(action[1]);
  st_.pose = pose_of(es);
  ++st_.step;
  if (es.done()) end_episode(r.crashed, es.path_length_m);
}

void Trainer::end_episode(bool crashed, double path_length_m) {
  TrainingEpisode e;
  e.step = st_.step;
  e.episode = st_.episode;
  e.episode_return = st_.episode_return;
  e.steps = static_cast<int64_t>(st_.episode_actions.size() / 2);
  e.crashed = crashed;
  e.path_length_m = path_length_m;
  log_->episode(e);
  st_.train_return_sum += st_.episode_return;
  ++st_.train_episodes;
  ++st_.episode;
  st_.episode_open = false;
}

void Trainer::update() {
  for (int u = 0; u < s_.updates_per_step; ++u) {
    torch::manual_seed(derive_seed(req_.seed, "rl.update", static_cast<uint64_t>(st_.updates)));
    Rng rng(derive_seed(req_.seed, "rl.sample", static_cast<uint64_t>(st_.updates)));
    const ReplayBatch batch = replay_.sample(s_.batch_size, rng);
    const UpdateStats stats = agent_.update(batch, st_.updates, rng);
    for (double v : {stats.critic_loss, stats.actor_loss, stats.temperature_loss, stats.curl_loss}) {
      if (!std::isfinite(v)) {
        throw RunError("non-finite loss at step " + std::to_string(st_.step) + " (critic " + std::to_string(stats.critic_loss) +
                       ", actor " + std::to_string(stats.actor_loss) + ", curl " + std::to_string(stats.curl_loss) +
                       "); the last good checkpoint is in " + ckpt_.string());
      }
    }
    replay_.update_priorities(batch.slot, stats.mean_abs_td);
    st_.losses.add(stats);
    ++st_.updates;
  }
}

// eval_episodes deterministic episodes of fixed seeds; the row averages what happened since the last one.
void Trainer::evaluate() {
  const auto outcomes = run_episodes(eval_env_, eval_obs_, eval_seeds_, max_steps_, s_.stack,
                                     [&](const uint8_t* o, int64_t n, float* a) { agent_.act(o, n, true, a); });
  TrainingEvaluation e;
  e.step = st_.step;
  e.episodes = static_cast<int>(outcomes.size());
  e.best_return = -1e300;
  for (const auto& o : outcomes) {
    e.mean_return += o.episode_return / static_cast<double>(outcomes.size());
    e.best_return = std::max(e.best_return, o.episode_return);
    e.successes += o.success ? 1 : 0;
    e.moving_successes += is_moving_success(o) ? 1 : 0;
    e.mean_path_m += o.path_length_m / static_cast<double>(outcomes.size());
  }
  e.train_episodes = st_.train_episodes;
  e.train_mean_return = st_.train_episodes ? st_.train_return_sum / st_.train_episodes : 0;
  const LossMeans::Means m = st_.losses.means();
  e.critic_loss = m.critic, e.actor_loss = m.actor, e.temperature_loss = m.temperature, e.curl_loss = m.curl;
  e.alpha = m.alpha, e.q_mean = m.q;
  e.steps_per_s = progress_->rate_per_s();
  log_->evaluation(e);
  if (better_than_best(e)) {  // best/ is replaced as a set, like checkpoint/
    st_.best_eval = e.mean_return;
    st_.best_moving = e.moving_successes;
    write_directory(best_.string(), [&](const std::string& partial) {
      agent_.save(partial);
      write_best_step(partial, e.step);
    });
  }
  st_.losses = LossMeans();
  st_.train_return_sum = 0;
  st_.train_episodes = 0;
}

bool Trainer::better_than_best(const TrainingEvaluation& e) const {
  EvalPoint best;
  best.mean_return = st_.best_eval;
  best.moving_successes = st_.best_moving;
  return better_evaluation(s_.best_by, e, best);
}

void Trainer::save_checkpoint() {
  write_directory(ckpt_.string(), [&](const std::string& dir) {
    agent_.save(dir);
    replay_.save(dir + "/replay.h5");
    write_checkpoint_state(dir, out_.string(), identity_, state_json(st_));
  });
}

}  // namespace

namespace {

RlSummary train_or_settle(const RlSettings& s, const RlRequest& req, const std::string& config_json) {
  const fs::path out = req.out, ckpt = out / "checkpoint";
  recover_directory(ckpt.string());  // a kill inside a save (before: checkpoint.old blocked every later save)
  recover_directory((out / "best").string());
  if (fs::exists(ckpt) && !req.resume) {
    throw InputError(ckpt.string() + ": a run is already here; pass --resume to continue it, or remove " + out.string());
  }
  at::set_num_threads(thread_budget());
  Trainer trainer(s, req, config_json);
  trainer.resume();
  RlSummary summary;
  if (trainer.finished()) {
    const TrainState& st = trainer.state();
    spdlog::info("{}: already at step {} (>= --steps {})", out.string(), st.step, s.steps);
    summary.steps = st.step;
    summary.updates = st.updates;
    summary.episodes = st.episode;
    summary.curve = read_learning_curve((out / "eval.csv").string());
    // Killed after the last checkpoint's rename: its registry row is what that run had left to finish.
    Registry(req.registry_path).settle_completed_run("rl_train", out.string(), "rl_state", (ckpt / "state.json").string());
    return summary;
  }
  trainer.open_run(config_json);
  const auto t0 = std::chrono::steady_clock::now();
  trainer.train();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.steps = trainer.state().step;
  summary.updates = trainer.state().updates;
  summary.episodes = trainer.state().episode;
  summary.steps_per_s = seconds > 0 ? static_cast<double>(s.steps) / seconds : 0;
  summary.curve = read_learning_curve((out / "eval.csv").string());  // the whole run, resumed parts included
  return summary;
}

}  // namespace

RlSummary run_rl_training(const RlSettings& s, const RlRequest& req, const std::string& config_json) {
  if (req.out.empty()) throw InputError("--out is required");
  agent_frame_kind(s.method, req.depth_source);  // a bad --depth-source before anything is touched
  const bool fresh = !fs::exists(req.out);
  try {
    return train_or_settle(s, req, config_json);
  } catch (...) {
    // A new run that fails with no checkpoint to resume from leaves nothing behind: not its CSV files, event
    // files or folder, which a later run would take for a run's progress.
    std::error_code ec;
    if (fresh && !fs::exists(fs::path(req.out) / "checkpoint" / "state.json", ec)) fs::remove_all(req.out, ec);
    throw;
  }
}

std::vector<EvalPoint> read_learning_curve(const std::string& eval_csv) {
  std::vector<EvalPoint> curve;
  std::ifstream in(eval_csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() < 7) throw InputError(eval_csv + ": malformed row '" + line + "'");
    EvalPoint p;
    p.step = static_cast<int64_t>(v[0]);
    p.mean_return = v[1];
    p.best_return = v[2];
    p.successes = static_cast<int>(v[3]);
    p.episodes = static_cast<int>(v[4]);
    p.train_mean_return = v[5];
    p.train_episodes = static_cast<int>(v[6]);
    curve.push_back(p);
  }
  return curve;
}

std::string format_learning_curve(const RlSummary& s) {
  std::ostringstream o;
  o << "    step  eval mean return  best  successes  train mean return (episodes)\n";
  for (const EvalPoint& p : s.curve) {
    char line[200];
    std::snprintf(line, sizeof(line), "%8lld  %16.3f  %5.2f  %5d/%-3d  %17.3f (%d)\n", static_cast<long long>(p.step),
                  p.mean_return, p.best_return, p.successes, p.episodes, p.train_mean_return, p.train_episodes);
    o << line;
  }
  return o.str();
}

}  // namespace dcuprl
