#include "evaluate/evaluator.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "core/blocks.h"
#include "collect/vector_env.h"
#include "collect/world.h"
#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/config.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/registry.h"
#include "core/rng.h"
#include "core/sha256.h"
#include "core/signals.h"
#include "core/threads.h"
#include "evaluate/episodes_file.h"
#include "evaluate/eval_summary.h"
#include "evaluate/eval_policy.h"
#include "rl_train/observation_source.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dcuprl {

EvaluationSettings read_evaluation_settings(const Config& c) {
  EvaluationSettings s;
  s.batch = c.get_in_range<int>("evaluate.batch", s.batch, 1, 4096);
  s.overlap = c.get<bool>("evaluate.overlap", s.overlap);
  s.block_episodes = c.get_in_range<int>("evaluate.block_episodes", s.block_episodes, 1, 1e6);
  s.max_episode_steps = c.get_in_range<int64_t>("evaluate.max_episode_steps", s.max_episode_steps, 0, 1e7);  // 0: the world's
  s.frames_episodes = c.get_in_range<int>("evaluate.frames_episodes", s.frames_episodes, 0, 1e6);
  s.episodes = c.get_in_range<int64_t>("evaluate.episodes", s.episodes, 1, 1e8);
  s.reward_edit = profile_reward_edit(c);
  s.precision = read_precision(c, "evaluate.precision");
  s.depth_graph = read_depth_graph(c);
  const std::string actions = c.get<std::string>("evaluate.actions", "mean");
  if (actions != "mean" && actions != "sampled") {
    throw InputError(c.origin_of("evaluate.actions") + ": evaluate.actions: expected mean or sampled, found " + actions);
  }
  s.sampled_actions = actions == "sampled";
  return s;
}

uint64_t evaluation_episode_seed(uint64_t eval_seed, int64_t episode) {
  return derive_seed(eval_seed, "evaluate.episode", static_cast<uint64_t>(episode));
}

namespace {

// The stored outcomes of a complete file holding exactly episodes [begin, end) of this evaluation, or
// false. A file of another evaluation is an error: mixing them would corrupt the result.
bool read_complete(const std::string& path, const EpisodesHeader& expected, int64_t begin, int64_t end,
                   std::vector<EpisodeRecord>* records) {
  if (!fs::exists(path)) return false;
  std::unique_ptr<EpisodesReader> reader;
  try {
    reader = std::make_unique<EpisodesReader>(path);
  } catch (const Error& e) {
    spdlog::warn("{}: unreadable, running its episodes again ({})", path, e.what());
    return false;
  }
  if (!same_evaluation(reader->header(), expected)) {
    throw InputError(path + ": written by another evaluation (policy " + reader->header().policy + ", world " +
                     reader->header().world + ", seed " + std::to_string(reader->header().seed) + ", checkpoint " +
                     reader->header().checkpoint + "); remove it or choose another --out");
  }
  std::vector<int64_t> want;
  for (int64_t k = begin; k < end; ++k) want.push_back(k);
  if (reader->episode_indices() != want) return false;
  for (int64_t k = begin; k < end; ++k) records->push_back(reader->read(k, false));
  return true;
}

EpisodeRow row_of(const EpisodeRecord& r) {
  const EpisodeOutcome& o = r.outcome;
  return {r.episode, static_cast<int64_t>(o.seed), o.steps, o.success, o.crashed, o.episode_return, o.path_length_m,
          o.min_clearance_m};
}

// In episode order: the sums behind the statistics then do not depend on the order the episodes finished
// in (a resumed run reads its finished blocks first), to the last bit.
std::vector<EpisodeOutcome> outcomes_of(const std::vector<EpisodeRecord>& records) {
  std::vector<const EpisodeRecord*> sorted;
  for (const EpisodeRecord& r : records) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(), [](const EpisodeRecord* a, const EpisodeRecord* b) { return a->episode < b->episode; });
  std::vector<EpisodeOutcome> out;
  for (const EpisodeRecord* r : sorted) out.push_back(r->outcome);
  return out;
}

void write_summary(const fs::path& out, const EvaluationSummary& s, const EpisodesHeader& h) {
  const json run = json::parse(h.config_json.empty() ? "{}" : h.config_json).value("run", json::object());
  json j{{"format", kEvalSummaryFormat}, {"version", 1}, {"policy", s.policy}, {"input", s.input},
         {"world", s.world}, {"agent", h.agent}, {"checkpoint", h.checkpoint}, {"seed", h.seed},
         {"training", run.value("training", json())}, {"max_steps", h.max_steps}, {"episodes", {s.first_episode, s.end_episode}}, {"stats", stats_json(s.stats)},
         {"seconds", s.seconds}, {"agent_steps_per_s", s.steps_per_s}, {"created_by", h.created_by}};
  write_file_atomically((out / "summary.json").string(), j.dump(1) + "\n");
}

void record_results(Registry& registry, int64_t run_id, const EvaluationSummary& s, const fs::path& out, bool with_metrics = true) {
  registry.add_file_artifact(run_id, "episodes", (out / "episodes.h5").string());
  registry.add_file_artifact(run_id, "eval_summary", (out / "summary.json").string());
  if (!with_metrics) return;  // a rerun of a complete evaluation: they are there already
  const EvalStats& st = s.stats;
  const std::pair<const char*, double> metrics[] = {
      {"success_rate", st.success_rate}, {"crash_rate", st.crash_rate}, {"success_ci95_lo", st.success_ci.lo},
      {"success_ci95_hi", st.success_ci.hi}, {"moving_success_rate", st.moving_success_rate},
      {"moving_success_ci95_lo", st.moving_success_ci.lo}, {"moving_success_ci95_hi", st.moving_success_ci.hi},
      {"mean_return", st.mean_return}, {"mean_path_m", st.mean_path_m},
      {"mean_speed_m_s", st.mean_speed_m_s}, {"agent_steps_per_s", s.steps_per_s}};
  for (const auto& [key, value] : metrics) {
    // A run completed from its files has no speed to report; 0 would read as a measurement.
    if (std::string(key) != "agent_steps_per_s" || s.steps_per_s > 0) registry.add_metric(run_id, st.episodes, key, value);
  }
}

// What is evaluated, resolved from the request: the world, the policy (an agent's checkpoint or a
// baseline), the depth model it observes through, and the header every episode file of the run carries.
struct ResolvedEvaluation {
  std::shared_ptr<const World> world;
  std::unique_ptr<EvalPolicy> policy;
  EpisodesHeader header;
  std::string depth_model;                     // "" unless the policy observes the network's depth
  AgentCheckpoint checkpoint;                  // the agent's (empty for a baseline)
  std::unique_ptr<ObservationSource> source;   // null for a policy that does not observe
};

void check_request(const EvaluationRequest& req) {
  if (req.out.empty()) throw InputError("--out is required");
  if (req.agent.empty() == req.policy.empty()) throw InputError("give exactly one of --agent DIR and --policy NAME");
  if (req.episodes < 1) throw InputError("--episodes must be >= 1");
  if (req.episode >= req.episodes) {
    throw InputError("--episode " + std::to_string(req.episode) + ": the evaluation has episodes 0.." +
                     std::to_string(req.episodes - 1));
  }
}

ResolvedEvaluation resolve_evaluation(const EvaluationSettings& s, const EvaluationRequest& req, const std::string& config_json) {
  std::shared_ptr<const World> world = World::load(req.world, s.reward_edit);
  std::unique_ptr<EvalPolicy> policy;
  EpisodesHeader h;
  std::string depth_model;
  AgentCheckpoint ckpt;
  if (!req.agent.empty()) {
    ckpt = resolve_agent_checkpoint(req.agent, req.checkpoint);
    // The source is checked (model | groundtruth) where the agent's frames are chosen.
    policy = make_agent_policy(ckpt, req.depth_source.empty() ? ckpt.depth_source : req.depth_source, s.batch, req.device,
                               s.precision, s.sampled_actions);
    depth_model = agent_depth_model(ckpt, policy->frame_kind());
    h.agent = req.agent;
    h.checkpoint = ckpt.label;
  } else {
    if (s.sampled_actions) throw InputError("evaluate.actions: sampled is for agents (--agent); --policy " + req.policy + " has no Gaussian");
    policy = make_baseline_policy(req.policy);
  }
  const int64_t world_max = world->spec().max_steps;
  h.max_steps = s.max_episode_steps > 0 ? std::min(s.max_episode_steps, world_max) : world_max;
  h.world = req.world;
  h.world_sha256 = world->sha256();
  h.policy = policy->name();
  h.input = policy->input();
  json registry_config = json::parse(config_json.empty() ? "{}" : config_json);  // + what the report groups by
  registry_config["run"] = {{"policy", h.policy}, {"input", h.input}, {"world", req.world}, {"agent", req.agent},
                            {"checkpoint", h.checkpoint}, {"seed", req.seed}, {"episodes", req.episodes},
                            {"max_steps", h.max_steps}, {"batch", s.batch}, {"precision", precision_name(s.precision)},
                            {"shard", std::to_string(req.shard_index) + "/" + std::to_string(req.shard_count)}};
  // What trained the agent, so that summary.json alone says which training seed a result belongs to.
  if (!req.agent.empty()) {
    registry_config["run"]["training"] = {{"method", ckpt.method}, {"depth_source", ckpt.depth_source},
                                          {"world", ckpt.world}, {"seed", ckpt.seed}, {"step", ckpt.step}};
  }
  h.config_json = registry_config.dump();
  h.created_by = git_revision();
  h.seed = req.seed;
  h.episodes_total = req.episodes;
  h.action_repeat = policy->action_repeat();
  h.precision = precision_name(s.precision);
  h.dt_s = world->spec().vehicle.dt_s * static_cast<double>(h.action_repeat);
  h.image_width = world->camera().width;
  h.image_height = world->camera().height;
  std::unique_ptr<ObservationSource> source;
  if (policy->observes()) {
    source = std::make_unique<ObservationSource>(policy->frame_kind(), depth_model, policy->obs_size(), s.batch, req.device,
                                                 s.precision, s.depth_graph);
    h.obs_size = source->size();  // the stored observation frames are the source's, one per step
    h.obs_channels = source->frame_channels();
  }
  ResolvedEvaluation ev;
  ev.world = std::move(world);
  ev.policy = std::move(policy);
  ev.header = std::move(h);
  ev.depth_model = std::move(depth_model);
  ev.checkpoint = std::move(ckpt);
  ev.source = std::move(source);
  return ev;
}

// The env instances the episodes fly in (`batch` of them) with the policy acting in all at once. Keeps a
// reference to the resolved evaluation, which must outlive it.
class EpisodeFlight {
 public:
  EpisodeFlight(const ResolvedEvaluation& ev, const EvaluationSettings& s)
      : ev_(ev), waves_(s.overlap ? 2 : 1), env_(ev.world, waves_ * s.batch, thread_budget()) {
    env_.set_action_repeat(ev.policy->action_repeat());
    if (waves_ > 1) spdlog::info("evaluate.overlap: {} env instances in 2 waves of {}", env_.size(), s.batch);
  }

  // What every run starts from: the step limit, the policy's frame stack, traces recorded.
  EpisodeRunOptions base_options() const {
    EpisodeRunOptions options;
    options.max_steps = ev_.header.max_steps;
    options.stack = ev_.policy->stack();
    options.observe = ev_.policy->observes();
    options.record_traces = true;
    options.waves = waves_;
    return options;
  }

  void run(const std::vector<uint64_t>& seeds, const EpisodeRunOptions& options) {
    run_episodes(env_, ev_.source.get(), seeds, options, [&](const uint8_t* obs, const std::vector<int>& envs, float* a) {
      ev_.policy->act(env_, obs, envs, a);
    });
  }

  EpisodeRecord to_record(int64_t k, const EpisodeOutcome& o, EpisodeTrace& trace) const {
    EpisodeRecord r;
    r.episode = k;
    r.outcome = o;
    if (o.crash_mesh >= 0) r.crash_obstacle = ev_.world->meshes().at(static_cast<size_t>(o.crash_mesh)).name;
    r.trace = std::move(trace);
    return r;
  }

 private:
  const ResolvedEvaluation& ev_;
  const int waves_;
  VectorEnv env_;
};

EvaluationSummary summary_of(const ResolvedEvaluation& ev, const EvaluationRequest& req) {
  EvaluationSummary summary;
  summary.out = req.out;
  summary.policy = ev.header.policy;
  summary.input = ev.header.input;
  summary.world = req.world;
  return summary;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One episode alone, frames included, to <out>/episode_K.h5: the replay of an episode of a large evaluation.
EvaluationSummary replay_episode(const ResolvedEvaluation& ev, EpisodeFlight& flight, const EvaluationRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  const EpisodesHeader& h = ev.header;
  EvaluationSummary summary = summary_of(ev, req);
  std::vector<EpisodeRecord> records;
  EpisodeRunOptions opt = flight.base_options();
  opt.record_frames = {true};
  opt.on_done = [&](size_t, const EpisodeOutcome& o, EpisodeTrace& trace) { records.push_back(flight.to_record(req.episode, o, trace)); };
  flight.run({evaluation_episode_seed(req.seed, req.episode)}, opt);
  const std::string path = (fs::path(req.out) / ("episode_" + std::to_string(req.episode) + ".h5")).string();
  write_episodes(path, h, records);
  summary.stats = summarize(outcomes_of(records), h.dt_s);
  summary.first_episode = req.episode;
  summary.end_episode = req.episode + 1;
  summary.seconds = seconds_since(t0);
  summary.steps_per_s = static_cast<double>(summary.stats.steps) / std::max(1e-9, summary.seconds);
  spdlog::info("episode {} (seed {}): {} after {} steps, return {:.3f}, path {:.2f} m -> {}", req.episode,
               records[0].outcome.seed, records[0].outcome.crashed ? "crash" : "success", records[0].outcome.steps,
               records[0].outcome.episode_return, records[0].outcome.path_length_m, path);
  return summary;
}

// --resume over a complete episodes.h5 (`done_records` its outcomes): killed between the episodes' rename
// and the end, the run had the summary, the metric rows and the blocks left to do; they are done here.
void settle_complete_evaluation(Registry& registry, int64_t run_id, const std::vector<EpisodeRecord>& done_records,
                                const EpisodesHeader& h, const fs::path& out, EvaluationSummary& summary) {
  registry.add_episodes(run_id, [&] {
    std::vector<EpisodeRow> rows;
    for (const auto& r : done_records) rows.push_back(row_of(r));
    return rows;
  }());
  summary.stats = summarize(outcomes_of(done_records), h.dt_s);
  summary.already_complete = true;
  if (!fs::exists(out / "summary.json")) write_summary(out, summary, h);
  record_results(registry, run_id, summary, out, registry.metric_series(run_id, "success_rate").empty());
  remove_block_folder((out / "episodes.h5").string());
}

// Runs the episodes of the pending blocks as one stream over the env instances, each block written as soon
// as its last episode ends and then handed to commit(records). Returns the agent steps run.
int64_t fly_pending_blocks(const std::vector<Block>& pending, const EvaluationSettings& s, const EvaluationRequest& req,
                           const ResolvedEvaluation& ev, EpisodeFlight& flight, int64_t end, Progress& progress,
                           const std::function<void(std::vector<EpisodeRecord>& records)>& commit) {
  struct OpenBlock {
    int64_t lo = 0;
    std::string path;
    std::vector<EpisodeRecord> records;
    size_t done = 0;
  };
  const int64_t B = s.block_episodes;
  const EpisodesHeader& h = ev.header;
  std::map<int64_t, OpenBlock> open;
  std::vector<int64_t> todo;
  for (const Block& block : pending) {
    open[block.id] = OpenBlock{block.begin, block.path, std::vector<EpisodeRecord>(static_cast<size_t>(block.size())), 0};
    for (int64_t k = block.begin; k < block.end; ++k) todo.push_back(k);
  }
  int64_t steps_run = 0;
  std::vector<uint64_t> seeds;
  EpisodeRunOptions opt = flight.base_options();
  for (int64_t k : todo) seeds.push_back(evaluation_episode_seed(req.seed, k));
  // Frames: the first evaluate.frames_episodes episodes, and the first crash of block 0 (what the report's
  // crash video shows). Which episode that is is known only once block 0's episodes have ended, so they
  // record frames while their index is below the lowest crash so far, and the frames that turn out not
  // to be needed are dropped before the block is written: its contents depend on the episodes alone.
  // (A replay alone would not do: the policy's float results differ in the last bits between a batch
  // and a single row at some network sizes, so the replayed episode is not the same.)
  const bool crash_frames = s.frames_episodes > 0 && ev.policy->observes() && open.count(0) > 0;
  int64_t lowest_crash = crash_frames ? std::min<int64_t>(B, end) : 0;
  std::vector<signed char> records_frames(todo.size(), -1);  // decided at each episode's first step
  if (s.frames_episodes > 0) {  // (without frames the renderer stays off for policies that do not observe)
    opt.record_frames_when = [&](size_t i) {
      if (records_frames[i] < 0) records_frames[i] = todo[i] < s.frames_episodes || todo[i] < lowest_crash;
      return records_frames[i] > 0;
    };
  }
  auto drop_frames = [](EpisodeRecord& r) {
    r.trace.rgb = std::vector<uint8_t>();
    r.trace.observation = std::vector<uint8_t>();
  };
  opt.on_done = [&](size_t i, const EpisodeOutcome& o, EpisodeTrace& trace) {
    const int64_t k = todo[i];
    OpenBlock& block = open.at(k / B);
    EpisodeRecord& record = block.records[static_cast<size_t>(k - block.lo)];
    record = flight.to_record(k, o, trace);
    if (crash_frames && k < B) {
      if (o.crashed && k < lowest_crash) {
        const int64_t previous = lowest_crash;  // a crash that is no longer the first, if any
        if (previous < std::min<int64_t>(B, end) && previous >= s.frames_episodes) {
          drop_frames(block.records[static_cast<size_t>(previous - block.lo)]);
        }
        lowest_crash = k;
      } else if (k >= s.frames_episodes) {
        drop_frames(record);
      }
    }
    steps_run += o.steps;
    progress.advance(1);
    if (++block.done < block.records.size()) return;
    write_episodes(block.path, h, block.records);  // writes <path>.partial and renames it itself
    commit(block.records);
    open.erase(k / B);
  };
  opt.stop = [] { return stop_requested(); };
  flight.run(seeds, opt);
  return steps_run;
}

// The evaluation of the shard's episodes in resumable blocks of <out>/episodes.h5.d, assembled into
// <out>/episodes.h5 with <out>/summary.json and the registry's episode and metric rows.
EvaluationSummary run_evaluation_blocks(const EvaluationSettings& s, const EvaluationRequest& req,
                                        const ResolvedEvaluation& ev, EpisodeFlight& flight) {
  const auto t0 = std::chrono::steady_clock::now();
  const EpisodesHeader& h = ev.header;
  const fs::path out = req.out;
  EvaluationSummary summary = summary_of(ev, req);
  const std::pair<int64_t, int64_t> shard = shard_range(req.episodes, req.shard_index, req.shard_count);
  const int64_t begin = shard.first, end = shard.second;  // plain names: lambdas capture them
  summary.first_episode = begin;
  summary.end_episode = end;
  const std::string episodes_path = (out / "episodes.h5").string();
  if (!req.resume && (fs::exists(episodes_path) || fs::exists(block_folder_path(episodes_path)))) {
    throw InputError(req.out + ": an evaluation is already here; pass --resume to continue or check it, or remove " + req.out);
  }
  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("evaluate", req.out, h.config_json, req.resume, "", "");
  summary.run_id = run_id;
  registry.guard_run(run_id, [&] { fs::create_directories(out); });
  if (!req.agent.empty()) {
    const std::string state = req.agent + "/checkpoint/state.json";
    registry.add_input(run_id, registry.run_of_artifact(state), state, sha256_file(state));
    if (!ev.depth_model.empty()) {
      registry.add_input(run_id, registry.run_of_artifact(ev.depth_model), ev.depth_model, ev.checkpoint.depth_model_sha256);
    }
  }
  std::vector<EpisodeRecord> done_records;
  if (read_complete(episodes_path, h, begin, end, &done_records)) {
    registry.record_run(run_id, [&] { settle_complete_evaluation(registry, run_id, done_records, h, out, summary); });
    return summary;
  }

  registry.record_run(run_id, [&] {
    std::vector<EpisodeRecord> all;  // every episode of the range, without its trace
    auto commit = [&](std::vector<EpisodeRecord>& block) {
      std::vector<EpisodeRow> rows;
      for (auto& r : block) {
        rows.push_back(row_of(r));
        r.trace = EpisodeTrace();
        all.push_back(std::move(r));
      }
      registry.add_episodes(run_id, rows);
    };
    // Blocks already on disk are kept (their episodes committed first, in block order); the rest run.
    const BlockPlan plan = plan_blocks(episodes_path, begin, end, s.block_episodes, [&](const Block& block) {
      std::vector<EpisodeRecord> records;
      if (!read_complete(block.path, h, block.begin, block.end, &records)) return false;
      commit(records);
      return true;
    });
    Progress progress("evaluate " + h.policy + " on " + req.world, static_cast<uint64_t>(end - begin), "episodes",
                      static_cast<uint64_t>(all.size()));
    const int64_t steps_run = fly_pending_blocks(plan.pending, s, req, ev, flight, end, progress, commit);
    throw_if_stop_requested("evaluate");
    progress.finish();
    assemble_blocks(plan.all, [&](const std::vector<std::string>& block_paths) { join_episodes(block_paths, episodes_path); });
    summary.stats = summarize(outcomes_of(all), h.dt_s);
    summary.seconds = seconds_since(t0);
    summary.steps_per_s = static_cast<double>(steps_run) / std::max(1e-9, summary.seconds);
    write_summary(out, summary, h);
    record_results(registry, run_id, summary, out);
    remove_block_folder(episodes_path);
  });
  return summary;
}

}  // namespace

EvaluationSummary run_evaluation(const EvaluationSettings& s, const EvaluationRequest& req, const std::string& config_json) {
  check_request(req);
  const ResolvedEvaluation ev = resolve_evaluation(s, req, config_json);
  EpisodeFlight flight(ev, s);
  if (req.episode >= 0) return replay_episode(ev, flight, req);
  return run_evaluation_blocks(s, req, ev, flight);
}

EvaluationSummary merge_evaluations(const std::vector<std::string>& shard_dirs, const std::string& out,
                              const std::string& registry_path) {
  if (shard_dirs.empty()) throw InputError("merge: no shard folders given");
  std::vector<std::string> parts;
  for (const std::string& d : shard_dirs) {
    const std::string p = (fs::path(d) / "episodes.h5").string();
    if (!fs::exists(p)) throw InputError(d + ": no episodes.h5 (an unfinished shard?)");
    parts.push_back(p);
  }
  const fs::path dir = out;
  const std::string joined = (dir / "episodes.h5").string();
  // A merge is never repeated over its own output: that would rewrite it and add a second registry row.
  if (fs::exists(joined)) throw InputError(joined + ": already exists (merged before); remove " + out + " to merge again");
  fs::create_directories(dir);
  // Frames as one run of the whole evaluation keeps them (run_evaluation): the first frames_episodes
  // episodes and the first crash when it lies in block 0. A shard holding part of block 0 kept its own
  // first crash's, which need not be the evaluation's.
  int64_t first_crash = -1, frames_episodes = 0, block_episodes = 0;
  for (const std::string& p : parts) {
    const EpisodesReader part(p);
    const json config = json::parse(part.header().config_json.empty() ? "{}" : part.header().config_json);
    frames_episodes = config.value("evaluate", json::object()).value("frames_episodes", 0);
    block_episodes = config.value("evaluate", json::object()).value("block_episodes", 50);
    for (int64_t k : part.episode_indices()) {
      if ((first_crash < 0 || k < first_crash) && part.read(k, false).outcome.crashed) first_crash = k;
    }
  }
  join_episodes(parts, joined, [&](int64_t k) { return k < frames_episodes || (k == first_crash && k < block_episodes); });
  EpisodesReader reader(joined);
  const EpisodesHeader& h = reader.header();
  std::vector<EpisodeRecord> records;
  for (int64_t k : reader.episode_indices()) records.push_back(reader.read(k, false));
  EvaluationSummary summary;
  summary.out = out;
  summary.policy = h.policy;
  summary.input = h.input;
  summary.world = h.world;
  summary.first_episode = reader.episode_indices().front();
  summary.end_episode = reader.episode_indices().back() + 1;
  if (static_cast<int64_t>(records.size()) != h.episodes_total) {
    spdlog::warn("{}: {} of the evaluation's {} episodes are present", joined, records.size(), h.episodes_total);
  }
  Registry registry(registry_path);
  json merged_config = json::parse(h.config_json);
  merged_config["run"]["shard"] = "merged from " + std::to_string(parts.size());
  summary.run_id = registry.start_run("evaluate", out, merged_config.dump(), false, "", "");
  registry.record_run(summary.run_id, [&] {
    for (const std::string& p : parts) registry.add_input(summary.run_id, registry.run_of_artifact(p), p, sha256_file(p));
    std::vector<EpisodeRow> rows;
    for (const auto& r : records) rows.push_back(row_of(r));
    registry.add_episodes(summary.run_id, rows);
    summary.stats = summarize(outcomes_of(records), h.dt_s);
    write_summary(dir, summary, h);
    record_results(registry, summary.run_id, summary, dir);
  });
  return summary;
}

std::string format_evaluation_summary(const EvaluationSummary& s) {
  const EvalStats& t = s.stats;
  char line[512];
  std::snprintf(line, sizeof(line),
                "%s (%s) on %s, episodes %lld..%lld: success %lld/%lld = %.1f%% [%.1f, %.1f] (Wilson 95%%), crash %lld, "
                "moving success %lld [%.1f, %.1f]%%, mean path %.2f m, mean speed %.3f m/s%s, %.1f agent steps/s\n",
                s.policy.c_str(), s.input.c_str(), s.world.c_str(), static_cast<long long>(s.first_episode),
                static_cast<long long>(s.end_episode - 1), static_cast<long long>(t.successes),
                static_cast<long long>(t.episodes), 100 * t.success_rate, 100 * t.success_ci.lo, 100 * t.success_ci.hi,
                static_cast<long long>(t.crashes), static_cast<long long>(t.moving_successes), 100 * t.moving_success_ci.lo,
                100 * t.moving_success_ci.hi, t.mean_path_m,
                t.mean_speed_m_s, t.hovering ? " (hovering)" : "", s.steps_per_s);
  return line;
}

}  // namespace dcuprl
