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
  s.max_episode_steps = c.get_in_range<int64_t>("rl.max_episode_steps", s.max_episode_steps, 0, 1e7);  // 0: the world's
  s.checkpoint_every = c.get_in_range<int64_t>("rl.checkpoint_every", s.checkpoint_every, 1, 1e9);
  s.action_repeat = c.get_in_range<int>("rl.action_repeat", s.action_repeat, 1, 1000);
  AgentOptions& a = s.agent;
  a.obs_size = c.get_in_range<int>("rl.obs_size", a.obs_size, 15, 1024);
  a.crop = c.get_in_range<int>("rl.crop", a.crop, 15, 1024);
  a.feature_dim = c.get_in_range<int>("rl.feature_dim", a.feature_dim, 1, 1e5);
  a.hidden = c.get_in_range<int>("rl.hidden", a.hidden, 1, 1e5);
  // rl.discount is per control period (the paper's 0.99 a 0.2 s step); a decision held for k periods is
  // discounted by discount^k, so the horizon in seconds, and the balance of a crash against the alive
  // reward it ends, stay the paper's whatever the action repeat.
  a.discount = std::pow(c.get_in_range<double>("rl.discount", a.discount, 0, 1, true), s.action_repeat);
  a.init_temperature = c.get_in_range<double>("rl.init_temperature", a.init_temperature, 0, 1e3, true);
  a.actor_lr = c.get_in_range<double>("rl.actor_lr", a.actor_lr, 0, 1e30, true);  // up to absurd: divergence is tested
  a.critic_lr = c.get_in_range<double>("rl.critic_lr", a.critic_lr, 0, 1e30, true);
  a.encoder_lr = c.get_in_range<double>("rl.encoder_lr", a.encoder_lr, 0, 1e30, true);
  a.alpha_lr = c.get_in_range<double>("rl.alpha_lr", a.alpha_lr, 0, 1e30, true);
  a.critic_tau = c.get_in_range<double>("rl.critic_tau", a.critic_tau, 0, 1, true);
  a.encoder_tau = c.get_in_range<double>("rl.encoder_tau", a.encoder_tau, 0, 1, true);
  a.actor_update_every = c.get_in_range<int>("rl.actor_update_every", a.actor_update_every, 1, 1e6);
  a.target_update_every = c.get_in_range<int>("rl.target_update_every", a.target_update_every, 1, 1e6);
  a.curl_update_every = c.get_in_range<int>("rl.curl_update_every", a.curl_update_every, 1, 1e6);
  a.curl = s.method.curl;
  s.reward_edit = profile_reward_edit(c);
  ReplayOptions& r = s.replay;
  r.capacity = c.get_in_range<int64_t>("rl.replay_capacity", r.capacity, 10, 1e9);
  r.alpha = c.get_in_range<double>("rl.per.alpha", r.alpha, 0, 1);
  r.beta_start = c.get_in_range<double>("rl.per.beta_start", r.beta_start, 0, 1);
  r.beta_end = c.get_in_range<double>("rl.per.beta_end", r.beta_end, 0, 1);
  r.beta_samplings = c.get_in_range<int64_t>("rl.per.beta_samplings", 0, 0, 1e12);  // 0: the run's updates (replay_options_for_run)
  r.epsilon = c.get_in_range<double>("rl.per.epsilon", r.epsilon, 0, 1, true);
  r.prioritized = s.method.prioritized;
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
  if (r.beta_samplings == 0) {
    r.beta_samplings = std::max<int64_t>(1, (s.steps - s.init_random_steps) * std::max(1, s.updates_per_step));
  }
  return r;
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
  double best_eval = -1e300;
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
              {"pose", s.pose},          {"best_eval", s.best_eval},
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
  if (j.contains("losses")) {  // older checkpoints start the row's averages afresh
    s.losses = j.at("losses").get<LossMeans>();
    s.train_return_sum = j.at("train_return_sum");
    s.train_episodes = j.at("train_episodes");
  }
  return s;
}

std::array<double, 3> pose_of(const EnvState& st) { return {st.vehicle.x, st.vehicle.y, st.vehicle.yaw}; }

}  // namespace

RlSummary run_rl_training(const RlSettings& s, const RlRequest& req, const std::string& config_json) {
  if (req.out.empty()) throw InputError("--out is required");
  const FrameKind kind = agent_frame_kind(s.method, req.depth_source);
  const fs::path out = req.out, ckpt = out / "checkpoint", best = out / "best";
  recover_directory(ckpt.string());  // a kill inside a save (before: checkpoint.old blocked every later save)
  recover_directory(best.string());
  if (fs::exists(ckpt) && !req.resume) {
    throw InputError(ckpt.string() + ": a run is already here; pass --resume to continue it, or remove " + out.string());
  }

  std::shared_ptr<const World> world = World::load(req.world, s.reward_edit);
  const int64_t max_steps = s.max_episode_steps > 0 ? std::min<int64_t>(s.max_episode_steps, world->spec().max_steps)
                                                    : world->spec().max_steps;
  const int threads = thread_budget();
  at::set_num_threads(threads);
  const std::string model_path = kind == FrameKind::predicted_depth ? req.depth_model : "";
  ObservationSource train_obs(kind, model_path, s.agent.obs_size, 1, req.device);
  ObservationSource eval_obs(kind, model_path, s.agent.obs_size, s.eval_episodes, req.device);
  VectorEnv env(world, 1, threads), eval_env(world, s.eval_episodes, threads);
  env.set_action_repeat(s.action_repeat);
  eval_env.set_action_repeat(s.action_repeat);
  AgentOptions agent_opt = s.agent;
  agent_opt.device = req.device;
  Agent agent(agent_opt, derive_seed(req.seed, "rl.init"));
  ReplayBuffer replay(replay_options_for_run(s));

  TrainState st;
  if (req.resume && fs::exists(ckpt / "state.json")) {
    json train_state;
    const AgentIdentity saved = read_checkpoint_state(out.string(), &train_state);
    if (saved.method != s.method.name || saved.world != req.world) {
      throw InputError(ckpt.string() + ": this checkpoint is of method " + saved.method + " on " + saved.world + ", not " +
                       s.method.name + " on " + req.world);
    }
    st = state_from(train_state);
    agent.load(ckpt.string());
    replay.load((ckpt / "replay.h5").string());
    spdlog::info("resuming {} at step {} ({} updates, replay {} transitions)", out.string(), st.step, st.updates,
                 replay.transitions());
  }
  RlSummary summary;
  if (st.step >= s.steps) {
    spdlog::info("{}: already at step {} (>= --steps {})", out.string(), st.step, s.steps);
    summary.steps = st.step;
    summary.updates = st.updates;
    summary.episodes = st.episode;
    summary.curve = read_learning_curve((out / "eval.csv").string());
    // Killed after the last checkpoint's rename: its registry row is what that run had left to finish.
    Registry(req.registry_path).settle_completed_run("rl_train", out.string(), "rl_state", (ckpt / "state.json").string());
    return summary;
  }
  if (st.episode_open) {  // re-fly the open episode: the env is deterministic given its seed and actions
    env.reset({0}, {derive_seed(req.seed, "rl.train_episode", static_cast<uint64_t>(st.episode))}, max_steps);
    for (size_t k = 0; k < st.episode_actions.size() / 2; ++k) {
      env.step({st.episode_actions[2 * k], st.episode_actions[2 * k + 1]});
    }
    if (pose_of(env.state(0)) != st.pose) {
      throw RunError(ckpt.string() + ": re-flying the open episode did not reach the saved pose (different build or world?)");
    }
  }

  Registry registry(req.registry_path);
  json registry_config = json::parse(config_json);  // + what the report groups runs by
  registry_config["run"] = {{"method", s.method.name}, {"world", req.world}, {"seed", req.seed},
                            {"depth_source", req.depth_source}, {"depth_model", model_path}};
  const int64_t run_id = registry.start_run("rl_train", out.string(), registry_config.dump(), req.resume, TORCH_VERSION, "");
  // What a killed run recorded after its checkpoint is recorded again from there (no duplicated metrics).
  if (req.resume) registry.remove_metrics_after(run_id, st.step);
  if (!model_path.empty()) {
    registry.add_input(run_id, registry.run_of_artifact(model_path), model_path, train_obs.model()->sha256());
  }
  const std::string eval_header =
      "step,eval_mean_return,eval_best_return,eval_successes,eval_episodes,train_mean_return,train_episodes,"
      "critic_loss,actor_loss,temperature_loss,curl_loss,alpha,q_mean,steps_per_s";
  const std::string episode_header = "step,episode,return,steps,crashed,path_length_m";
  std::ofstream eval_csv, episode_csv;
  std::unique_ptr<EventWriter> events;  // <out>/tensorboard: every value of both CSVs, tagged <csv>/<column>
  registry.guard_run(run_id, [&] {
    fs::create_directories(out);
    keep_csv_rows_through((out / "eval.csv").string(), eval_header, st.step);
    keep_csv_rows_through((out / "episodes.csv").string(), episode_header, st.step);
    eval_csv.open(out / "eval.csv", std::ios::app);
    episode_csv.open(out / "episodes.csv", std::ios::app);
    if (!eval_csv || !episode_csv) throw RunError(out.string() + ": cannot write eval.csv or episodes.csv (read-only folder?)");
    events = std::make_unique<EventWriter>((out / "tensorboard").string(), st.step);
  });

  AgentIdentity identity;
  identity.method = s.method.name;
  identity.world = req.world;
  identity.depth_source = req.depth_source;
  identity.seed = req.seed;
  identity.max_episode_steps = max_steps;
  identity.action_repeat = s.action_repeat;
  identity.obs_size = s.agent.obs_size;
  identity.crop = s.agent.crop;
  identity.config_json = config_json;
  if (!model_path.empty()) identity.depth_model = model_path, identity.depth_model_sha256 = train_obs.model()->sha256();
  auto save_checkpoint = [&] {
    write_directory(ckpt.string(), [&](const std::string& dir) {
      agent.save(dir);
      replay.save(dir + "/replay.h5");
      write_checkpoint_state(dir, out.string(), identity, state_json(st));
    });
  };

  std::vector<uint64_t> eval_seeds;
  for (int k = 0; k < s.eval_episodes; ++k) eval_seeds.push_back(derive_seed(req.seed, "rl.eval_episode", static_cast<uint64_t>(k)));
  std::vector<uint8_t> frame(train_obs.frame_bytes()), obs(replay.stack_bytes());
  Progress progress("rl_train " + s.method.name, static_cast<uint64_t>(s.steps), "steps", static_cast<uint64_t>(st.step));
  const auto t0 = std::chrono::steady_clock::now();

  registry.record_run(run_id, [&] {
    while (st.step < s.steps) {
      if (!st.episode_open) {
        env.reset({0}, {derive_seed(req.seed, "rl.train_episode", static_cast<uint64_t>(st.episode))}, max_steps);
        train_obs.observe(env, {0}, frame.data());
        replay.start_episode(frame.data());
        st.episode_open = true;
        st.episode_return = 0;
        st.episode_actions.clear();
      }
      float action[2];
      if (st.step < s.init_random_steps) {
        Rng rng(derive_seed(req.seed, "rl.random_action", static_cast<uint64_t>(st.step)));
        action[0] = static_cast<float>(rng.uniform(-1, 1));
        action[1] = static_cast<float>(rng.uniform(-1, 1));
      } else {
        torch::manual_seed(derive_seed(req.seed, "rl.act", static_cast<uint64_t>(st.step)));
        replay.latest_stack(obs.data());
        agent.act(obs.data(), 1, false, action);
      }
      env.step({action[0], action[1]});
      const EnvState& es = env.state(0);
      const StepResult& r = env.last_step(0);
      train_obs.observe(env, {0}, frame.data());
      replay.add_step(action, static_cast<float>(r.reward), r.crashed, frame.data());
      st.episode_return += r.reward;
      st.episode_actions.push_back(action[0]);
      st.episode_actions.push_back(action[1]);
      st.pose = pose_of(es);
      ++st.step;
      const int64_t ep_steps = static_cast<int64_t>(st.episode_actions.size() / 2);
      if (es.done()) {
        episode_csv << st.step << "," << st.episode << "," << st.episode_return << "," << ep_steps << ","
                    << (r.crashed ? 1 : 0) << "," << es.path_length_m << "\n";
        const std::pair<const char*, double> row[] = {{"episode", static_cast<double>(st.episode)}, {"return", st.episode_return},
                                                     {"steps", static_cast<double>(ep_steps)}, {"crashed", r.crashed ? 1.0 : 0.0},
                                                     {"path_length_m", es.path_length_m}};
        for (const auto& [column, value] : row) events->scalar(st.step, std::string("episodes/") + column, value);
        registry.add_metric(run_id, st.step, "train_return", st.episode_return);
        st.train_return_sum += st.episode_return;
        ++st.train_episodes;
        ++st.episode;
        st.episode_open = false;
      }
      if (st.step > s.init_random_steps) {
        for (int u = 0; u < s.updates_per_step; ++u) {
          torch::manual_seed(derive_seed(req.seed, "rl.update", static_cast<uint64_t>(st.updates)));
          Rng rng(derive_seed(req.seed, "rl.sample", static_cast<uint64_t>(st.updates)));
          const ReplayBatch batch = replay.sample(s.batch_size, rng);
          const UpdateStats stats = agent.update(batch, st.updates, rng);
          for (double v : {stats.critic_loss, stats.actor_loss, stats.temperature_loss, stats.curl_loss}) {
            if (!std::isfinite(v)) {
              throw RunError("non-finite loss at step " + std::to_string(st.step) + " (critic " +
                             std::to_string(stats.critic_loss) + ", actor " + std::to_string(stats.actor_loss) + ", curl " +
                             std::to_string(stats.curl_loss) + "); the last good checkpoint is in " + ckpt.string());
            }
          }
          replay.update_priorities(batch.slot, stats.mean_abs_td);
          st.losses.add(stats);
          ++st.updates;
        }
      }
      progress.advance(1);
      if (st.step % s.eval_every == 0 || st.step == s.steps) {
        const auto outcomes = run_episodes(eval_env, eval_obs, eval_seeds, max_steps, s.stack,
                                           [&](const uint8_t* o, int64_t n, float* a) { agent.act(o, n, true, a); });
        EvalPoint p;
        p.step = st.step;
        p.episodes = static_cast<int>(outcomes.size());
        p.best_return = -1e300;
        for (const auto& e : outcomes) {
          p.mean_return += e.episode_return / static_cast<double>(outcomes.size());
          p.best_return = std::max(p.best_return, e.episode_return);
          p.successes += e.success ? 1 : 0;
        }
        p.train_episodes = st.train_episodes;
        p.train_mean_return = st.train_episodes ? st.train_return_sum / st.train_episodes : 0;
        summary.curve.push_back(p);
        const double rate = progress.rate_per_s();
        const LossMeans::Means m = st.losses.means();
        char row[512];
        std::snprintf(row, sizeof(row), "%lld,%.4f,%.4f,%d,%d,%.4f,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.3f",
                      static_cast<long long>(p.step), p.mean_return, p.best_return, p.successes, p.episodes,
                      p.train_mean_return, p.train_episodes, m.critic, m.actor, m.temperature, m.curl, m.alpha, m.q, rate);
        eval_csv << row << "\n";
        eval_csv.flush();
        episode_csv.flush();
        // eval.csv's columns: all to TensorBoard, all but the two episode counts to the registry.
        const std::pair<const char*, double> columns[] = {
            {"eval_mean_return", p.mean_return}, {"eval_best_return", p.best_return}, {"eval_successes", p.successes},
            {"eval_episodes", p.episodes}, {"train_mean_return", p.train_mean_return}, {"train_episodes", p.train_episodes},
            {"critic_loss", m.critic}, {"actor_loss", m.actor}, {"temperature_loss", m.temperature}, {"curl_loss", m.curl},
            {"alpha", m.alpha}, {"q_mean", m.q}, {"steps_per_s", rate}};
        for (const auto& [column, value] : columns) {
          events->scalar(p.step, std::string("eval/") + column, value);
          if (std::strcmp(column, "eval_episodes") != 0 && std::strcmp(column, "train_episodes") != 0) {
            registry.add_metric(run_id, p.step, column, value);
          }
        }
        events->flush();
        if (p.mean_return > st.best_eval) {  // best/ is replaced as a set, like checkpoint/
          st.best_eval = p.mean_return;
          write_directory(best.string(), [&](const std::string& partial) {
            agent.save(partial);
            write_file_atomically(partial + "/step.txt", std::to_string(p.step) + "\n");
          });
        }
        st.losses = LossMeans();
        st.train_return_sum = 0;
        st.train_episodes = 0;
      }
      if (st.step % s.checkpoint_every == 0 || st.step == s.steps || stop_requested()) save_checkpoint();
      throw_if_stop_requested("rl_train");
    }
    progress.finish();
    registry.add_file_artifact(run_id, "rl_state", (ckpt / "state.json").string());
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.steps = st.step;
  summary.updates = st.updates;
  summary.episodes = st.episode;
  summary.steps_per_s = seconds > 0 ? static_cast<double>(s.steps) / seconds : 0;
  summary.curve = read_learning_curve((out / "eval.csv").string());  // the whole run, resumed parts included
  return summary;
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
