#include "evaluate/report_model.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/build_info.h"
#include "evaluate/report.h"
#include "evaluate/report_seeds.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dcuprl {

namespace {

const std::vector<std::string> kMethodOrder = {"depth_cuprl", "curl_depth", "curl_rgb", "sac_cnn_prio",
                                               "random",      "circle",     "stationary"};

struct Run {
  RunRecord rec;
  json config;  // the registry's config_json, parsed ({} when it is not JSON)
  const json& run() const {
    static const json empty = json::object();
    return config.contains("run") ? config["run"] : empty;
  }
  std::string field(const char* key) const {
    const json& r = run();
    if (!r.contains(key)) return "";
    return r[key].is_string() ? r[key].get<std::string>() : r[key].dump();
  }
  // An rl_train run's agent_label: its method, marked where it trained on ground-truth depth.
  std::string training_label() const { return agent_label(field("method"), field("depth_source") == "groundtruth"); }
};

// The newest row of each (stage, name): the one whose results count.
using NewestRuns = std::map<std::pair<std::string, std::string>, const Run*>;

std::string pct(double v) { return format_number("%.1f", 100 * v); }

// "rate % [lower, upper]" in percent.
std::string interval_text(double rate, const Interval& ci) {
  return pct(rate) + " [" + pct(ci.lo) + ", " + pct(ci.hi) + "]";
}

std::string canonical(const std::string& path) { return fs::weakly_canonical(fs::absolute(path)).string(); }

// Whether a registry run name is a path inside root (depth_eval names are "<model> on <data>").
bool inside(const std::string& name, const fs::path& root) {
  const std::string a = canonical(name.substr(0, name.find(" on "))), r = canonical(root.string());
  return a.size() > r.size() && a.compare(0, r.size(), r) == 0 && a[r.size()] == '/';
}

std::string duration_of(const RunRecord& r) {
  std::tm a{}, b{};
  if (r.started_at.empty() || r.finished_at.empty()) return "";
  if (!strptime(r.started_at.c_str(), "%Y-%m-%dT%H:%M:%SZ", &a) || !strptime(r.finished_at.c_str(), "%Y-%m-%dT%H:%M:%SZ", &b)) return "";
  const double s = std::difftime(timegm(&b), timegm(&a));
  return s < 120 ? format_number("%.0f s", s) : format_number("%.1f min", s / 60);
}

// The reward and network scale an rl_train run used, against the paper's.
std::string training_task(const json& config) {
  const json rl = config.value("rl", json::object());
  const json reward = rl.value("reward", json::object());
  const std::string kind = reward.value("kind", std::string());
  const double crash = reward.value("crash", -1.0), step = reward.value("step", 0.01);
  const double target = reward.value("speed_target_m_s", 0.0);
  const auto g = [](double v) { return format_number("%g", v); };
  const std::string pace = target > 0 ? "min(forward speed, " + g(target) + " m/s) / " + g(target) + " m/s" : "forward speed / maximum";
  std::string t = kind == "speed"      ? "reward 'speed' (the alive reward x " + pace + ", " + g(crash) +
                                         " on a crash; not the paper's: hovering earns nothing)"
                  : kind == "coverage" ? "reward 'coverage' (the alive reward + a bonus a new cell, " + g(crash) +
                                             " on a crash; not the paper's)"
                  : kind == "paper"    ? "the paper's reward (+" + g(step) + " a step alive, " + g(crash) + " on a crash" +
                                             (crash == -1.0 ? ")" : "; paper -1)")
                                       : "the world's reward block (the shipped worlds': the paper's, +0.01 a step "
                                         "alive, -1 on a crash)";
  const double near = reward.value("near_clearance_m", 0.0), near_penalty = reward.value("near_penalty", 0.0);
  if (near > 0 && near_penalty > 0) {
    t += ", minus up to " + g(near_penalty) + " a period nearer than " + g(near) + " m to an obstacle (not the paper's)";
  }
  t += ", action repeat " + std::to_string(rl.value("action_repeat", 1)) + " (paper 1), observations " +
       std::to_string(rl.value("obs_size", 100)) + " px cropped to " + std::to_string(rl.value("crop", 84)) +
       " (paper 100 / 84), batch " + std::to_string(rl.value("batch_size", 128)) + " (paper code 128), hidden " +
       std::to_string(rl.value("hidden", 1024)) + " (paper 1024), initial temperature " +
       g(rl.value("init_temperature", 0.1)) + " (paper 0.1)";
  return t;
}

// Every run inside the folder (the pipeline's own row names the folder itself), its configuration parsed.
std::vector<Run> runs_in_folder(const Registry& registry, const std::string& runs_dir) {
  std::vector<Run> runs;
  for (const RunRecord& r : registry.runs()) {
    const bool ours = r.stage == "pipeline" ? fs::weakly_canonical(fs::absolute(r.name)) == fs::weakly_canonical(fs::absolute(runs_dir))
                                            : inside(r.name, runs_dir);
    if (!ours) continue;
    Run run{r, json::object()};
    try {
      run.config = json::parse(r.config_json.empty() ? "{}" : r.config_json);
    } catch (const json::exception&) {
    }
    runs.push_back(std::move(run));
  }
  return runs;
}

NewestRuns newest_runs(const std::vector<Run>& runs) {
  NewestRuns newest;
  for (const Run& r : runs) {
    auto& slot = newest[{r.rec.stage, r.rec.name}];
    if (!slot || slot->rec.id < r.rec.id) slot = &r;
  }
  return newest;
}

// Every row that did not finish, and which row superseded it.
std::vector<std::string> unfinished_runs(const std::vector<Run>& runs, const NewestRuns& newest) {
  std::vector<std::string> problems;
  for (const Run& r : runs) {
    if (r.rec.status == "finished") continue;
    const Run* n = newest.at({r.rec.stage, r.rec.name});
    std::string msg = r.rec.stage + " run #" + std::to_string(r.rec.id) + " (" + r.rec.name + ") is " +
                      (r.rec.status.empty() ? "without status" : r.rec.status);
    if (n != &r) msg += "; superseded by run #" + std::to_string(n->rec.id) + " (" + n->rec.status + ")";
    problems.push_back(msg);
  }
  return problems;
}

// One evaluation: counts from the registry's episode rows, trajectories and motion measures from its file.
ReportEvaluation gather_evaluation(const Registry& registry, const Run& run, int map_episodes,
                                   std::vector<std::string>& problems) {
  ReportEvaluation e;
  e.run_id = run.rec.id;
  for (const ArtifactRecord& a : registry.artifacts(run.rec.id)) {
    if (a.kind == "episodes") e.episodes_path = a.path;
  }
  e.policy = run.field("policy");
  e.world = run.field("world");
  e.input = run.field("input");
  const std::string id = std::to_string(run.rec.id);
  const std::vector<EpisodeRow> rows = registry.episodes(run.rec.id);
  if (e.episodes_path.empty() || !fs::exists(e.episodes_path)) {
    problems.push_back("evaluate run #" + id + " (" + run.rec.name + "): no episodes file" +
                       (e.episodes_path.empty() ? "" : " (" + e.episodes_path + " is missing)") + "; " +
                       std::to_string(rows.size()) + " episode rows in the registry");
  } else {
    EpisodesReader reader(e.episodes_path);
    e.header = reader.header();
    // Trajectories only where the map draws them: the first map_episodes, and every crash's last pose.
    for (int64_t k : reader.episode_indices()) {
      EpisodeRecord r = reader.read(k, false);
      if (e.records.size() < static_cast<size_t>(map_episodes) || r.outcome.crashed) r = reader.read(k, true);
      e.records.push_back(std::move(r));
    }
    if (rows.size() != e.records.size()) {
      problems.push_back(e.episodes_path + ": " + std::to_string(e.records.size()) + " episodes, but the registry holds " +
                         std::to_string(rows.size()) + " rows for run #" + id);
    }
    if (e.policy.empty()) e.policy = e.header.policy, e.world = e.header.world, e.input = e.header.input;
  }
  e.label = evaluation_label(e.policy, e.input);
  std::vector<EpisodeOutcome> outcomes;
  for (const auto& r : e.records) outcomes.push_back(r.outcome);
  e.stats = summarize(outcomes, e.header.dt_s > 0 ? e.header.dt_s : 0.2);
  return e;
}

// The newest evaluate runs, a shard that `evaluate merge` joined counted in the merged evaluation only.
std::vector<ReportEvaluation> gather_evaluations(const Registry& registry, const NewestRuns& newest, int map_episodes,
                                                 std::vector<std::string>& problems) {
  const std::vector<int64_t> shards = registry.inputs_within_stage("evaluate");
  const std::set<int64_t> merged_shards(shards.begin(), shards.end());
  std::map<std::string, std::string> agent_seed;  // rl_train folder -> training seed
  for (const auto& [key, run] : newest) {
    if (key.first == "rl_train") agent_seed[canonical(key.second)] = run->field("seed");
  }
  std::vector<ReportEvaluation> evals;
  for (const auto& [key, run] : newest) {
    if (key.first != "evaluate" || merged_shards.count(run->rec.id)) continue;
    evals.push_back(gather_evaluation(registry, *run, map_episodes, problems));
    const std::string agent = run->field("agent");
    const auto seed = agent.empty() ? agent_seed.end() : agent_seed.find(canonical(agent));
    if (seed != agent_seed.end()) evals.back().training_seed = seed->second;
  }
  std::sort(evals.begin(), evals.end(), [](const ReportEvaluation& a, const ReportEvaluation& b) {
    return std::make_tuple(a.world, method_rank(a.policy), a.policy) < std::make_tuple(b.world, method_rank(b.policy), b.policy);
  });
  return evals;
}

std::vector<WorldCurves> gather_curves(const Registry& registry, const NewestRuns& newest) {
  std::map<std::string, std::vector<const Run*>> training;  // world -> rl_train runs
  for (const auto& [key, run] : newest) {
    if (key.first == "rl_train") training[run->field("world")].push_back(run);
  }
  std::vector<WorldCurves> curves;
  for (auto& [world, list] : training) {
    std::sort(list.begin(), list.end(), [](const Run* a, const Run* b) { return method_rank(a->field("method")) < method_rank(b->field("method")); });
    WorldCurves c;
    c.world = world;
    std::set<int64_t> eval_episodes;
    for (const Run* r : list) {
      const json rl = r->config.value("rl", json::object());
      const bool counted = rl.contains("eval_episodes") && rl["eval_episodes"].is_number_integer();
      if (counted) eval_episodes.insert(rl["eval_episodes"].get<int64_t>());
      c.agents.push_back({r->training_label(), r->field("seed"), registry.metric_series(r->rec.id, "train_return"),
                          registry.metric_series(r->rec.id, "eval_mean_return"), registry.metric_series(r->rec.id, "eval_successes"),
                          counted ? rl["eval_episodes"].get<int64_t>() : 0});
    }
    c.eval_episodes.assign(eval_episodes.begin(), eval_episodes.end());
    curves.push_back(std::move(c));
  }
  return curves;
}

// The depth quality table and sample sheets of the newest depth_eval runs.
void gather_depth_evaluations(const Registry& registry, const NewestRuns& newest, ReportModel& model) {
  model.depth.header = depth_metrics_header();
  for (const auto& [key, run] : newest) {
    if (key.first != "depth_eval") continue;
    const std::string id = std::to_string(run->rec.id);
    for (const DepthMetricsRow& r : registry.depth_metrics(run->rec.id)) {
      std::vector<std::string> row{"#" + id, r.data, r.predictor, r.split, r.scaling};
      for (double v : {r.abs_rel, r.sq_rel, r.rmse, r.rmse_log, r.a1, r.a2, r.a3}) row.push_back(format_number("%.3f", v));
      model.depth.rows.push_back(row);
    }
    auto metric = [&](const std::string& key) {
      const auto series = registry.metric_series(run->rec.id, key);
      return series.empty() ? std::nan("") : series.back().value;
    };
    if (metric("pose_snippets") > 0) {
      model.depth_notes.push_back(
          "PoseNet (#" + id + ") against the stored poses over " + format_number("%.0f", metric("pose_snippets")) +
          " 5-frame snippets, frames " + format_number("%.0f", metric("pose_stride")) +
          " apart (SC-SfMLearner's test_pose.py: scale-aligned ATE, rotation error): ATE " +
          format_number("%.4f", metric("pose_ate_mean")) + " ± " + format_number("%.4f", metric("pose_ate_std")) +
          " m, rotation error " + format_number("%.3f", metric("pose_re_deg_mean")) + " ± " +
          format_number("%.3f", metric("pose_re_deg_std")) + "°.");
    }
    for (const ArtifactRecord& a : registry.artifacts(run->rec.id)) {
      if (a.kind != "depth_samples" || !fs::exists(a.path)) continue;
      model.depth_samples.push_back({a.path, "depth_samples_" + id + fs::path(a.path).extension().string()});
    }
  }
}

// What trained the depth network: the paper's objective alone, or with a declared addition.
std::vector<std::string> depth_training_notes(const NewestRuns& newest) {
  std::vector<std::string> notes;
  for (const auto& [key, run] : newest) {
    if (key.first != "depth_pretrain" && key.first != "depth_finetune") continue;
    const std::string stage = key.first.substr(6);
    const json stage_config = run->config.value("depth", json::object()).value(stage, json::object());
    const double supervision = stage_config.value("supervision", 0.0);
    const int64_t warmup = stage_config.value("pose_warmup", int64_t{0});
    const int64_t iterations = stage_config.value("iterations", int64_t{0});
    const bool trains_pose = run->config.value("depth", json::object()).value("warmup_trains_pose_net", true);
    std::string note = key.first + " (#" + std::to_string(run->rec.id) + "): SC-SfMLearner's self-supervised objective";
    if (warmup > 0 && iterations > 0 && warmup >= iterations) {
      note += " with the true relative poses in the warp throughout (pose warm start over all " + std::to_string(iterations) +
              (trains_pose ? " iterations, PoseNet regressed on them; not in the paper)" : " iterations, PoseNet not run; not in the paper)");
    } else if (warmup > 0) {
      note += " after a pose warm start of " + std::to_string(warmup) + " iterations (true relative poses, not in the paper)";
    }
    note += supervision > 0 ? format_number(" + ground-truth depth term, weight %g (not in the paper)", supervision) : ", no depth labels";
    notes.push_back(note);
  }
  return notes;
}

// The scale of the runs behind the report, against the paper's.
std::string scale_text(const std::vector<Run>& runs, const NewestRuns& newest, const std::vector<ReportEvaluation>& evals) {
  std::map<std::string, std::set<std::string>> seeds;  // method@world -> training seeds
  for (const auto& [key, run] : newest) {
    if (key.first == "rl_train") seeds[run->training_label() + "@" + run->field("world")].insert(run->field("seed"));
  }
  std::set<std::string> profiles, tasks;
  int64_t rl_steps = -1, eval_episodes = -1, eval_limit = -1;
  size_t max_seeds = 0;
  for (const auto& [k, s] : seeds) max_seeds = std::max(max_seeds, s.size());
  for (const Run& r : runs) {
    if (r.config.contains("profile") && r.config["profile"].is_string()) profiles.insert(r.config["profile"].get<std::string>());
    if (r.rec.stage == "rl_train" && r.config.contains("rl") && r.config["rl"].contains("steps")) rl_steps = r.config["rl"]["steps"];
    if (r.rec.stage == "rl_train") tasks.insert(training_task(r.config));
  }
  for (const ReportEvaluation& e : evals) {
    eval_episodes = std::max<int64_t>(eval_episodes, e.stats.episodes);
    eval_limit = std::max<int64_t>(eval_limit, e.header.max_steps);
  }
  std::string profile;
  for (const auto& p : profiles) profile += (profile.empty() ? "" : ", ") + p;
  std::ostringstream scale;
  scale << "Profile: " << (profile.empty() ? "unknown" : profile) << ". Training steps per agent: "
        << (rl_steps < 0 ? std::string("none") : std::to_string(rl_steps)) << " decisions (paper 100,000); evaluation episodes per "
        << "method and world: " << (eval_episodes < 0 ? std::string("none") : std::to_string(eval_episodes))
        << " (paper 1,000); episode step limit: " << (eval_limit < 0 ? std::string("-") : std::to_string(eval_limit))
        << " (paper 1,000); training seeds per method: " << max_seeds << " (paper profile 3). Wilson intervals cover "
        << "evaluation noise only, not the spread between training seeds.";
  for (const std::string& t : tasks) scale << " Training: " << t << ".";
  return scale.str();
}

// Per-world result tables: one row an evaluation, with its agent's training seed.
std::vector<WorldResults> results_tables(const std::vector<Run>& runs, const std::vector<ReportEvaluation>& evals) {
  std::map<int64_t, const Run*> by_id;
  for (const Run& r : runs) by_id[r.rec.id] = &r;
  std::map<std::string, ReportTable> tables;
  for (const ReportEvaluation& e : evals) {
    const Run& run = *by_id.at(e.run_id);
    ReportTable& t = tables[e.world];
    if (t.header.empty()) t.header = results_header();
    std::vector<std::string> notes;
    const std::string shard = run.field("shard");
    if (!shard.empty() && shard != "0/1") notes.push_back("shard " + shard);
    if (run.rec.status != "finished") notes.push_back("run " + run.rec.status);
    if (e.records.empty()) notes.push_back("no episodes");
    t.rows.push_back(results_row(e, run.field("checkpoint"), notes));
  }
  std::vector<WorldResults> results;
  for (auto& [world, table] : tables) results.push_back({world, std::move(table), ""});
  return results;
}

void gather_runs_section(const std::vector<Run>& runs, ReportModel& model) {
  model.runs.header = {"id", "stage", "name", "status", "started", "finished", "duration", "seed", "git revision"};
  std::set<std::string> revisions;
  for (const Run& r : runs) {
    model.runs.rows.push_back({std::to_string(r.rec.id), r.rec.stage, r.rec.name, r.rec.status, r.rec.started_at,
                               r.rec.finished_at, duration_of(r.rec), r.field("seed"), r.rec.git_rev});
    if (!r.rec.git_rev.empty()) revisions.insert(r.rec.git_rev);
    model.configurations.push_back({r.rec.id, r.rec.stage + " " + r.rec.name, r.config.dump(1)});
  }
  model.revisions.assign(revisions.begin(), revisions.end());
}

}  // namespace

std::vector<std::string> depth_metrics_header() {
  return {"run", "data", "predictor", "split", "scaling", "AbsRel", "SqRel", "RMSE", "RMSE log", "d<1.25", "d<1.25^2", "d<1.25^3"};
}

std::vector<std::string> results_header() {
  return {"method", "input", "training seed", "checkpoint", "episodes", "success", "crash", "success rate % [Wilson 95%]", "moving success",
          "moving success % [Wilson 95%]", "mean path m", "mean speed m/s", "net displacement m", "cells visited", "note"};
}

std::vector<std::string> results_row(const ReportEvaluation& e, const std::string& checkpoint, std::vector<std::string> notes) {
  const EvalStats& s = e.stats;
  if (s.hovering) notes.insert(notes.begin(), "hovering (mean speed < " + format_number("%g", kHoveringSpeedMS) + " m/s)");
  if (is_baseline(e.policy)) notes.insert(notes.begin(), "baseline, no training");
  std::string note;
  for (const std::string& n : notes) note += (note.empty() ? "" : "; ") + n;
  return {e.policy, e.input, e.training_seed.empty() ? "-" : e.training_seed, checkpoint.empty() ? "-" : checkpoint,
          std::to_string(s.episodes), std::to_string(s.successes), std::to_string(s.crashes),
          interval_text(s.success_rate, s.success_ci), std::to_string(s.moving_successes),
          interval_text(s.moving_success_rate, s.moving_success_ci), format_number("%.2f", s.mean_path_m),
          format_number("%.3f", s.mean_speed_m_s), format_number("%.2f", s.mean_net_displacement_m),
          format_number("%.1f", s.mean_cells), note};
}

int method_rank(const std::string& m) {
  auto it = std::find(kMethodOrder.begin(), kMethodOrder.end(), m);
  return static_cast<int>(it - kMethodOrder.begin());
}

bool is_baseline(const std::string& m) { return m == "random" || m == "circle" || m == "stationary"; }

std::string agent_label(const std::string& method, bool groundtruth) {
  return groundtruth ? method + "_groundtruth" : method;
}

std::string evaluation_label(const std::string& policy, const std::string& input) {
  auto starts_with_groundtruth = [&](size_t at) { return input.compare(at, std::strlen(kGroundTruthDepthInput), kGroundTruthDepthInput) == 0; };
  const size_t trained = input.find(kTrainedOnInfix);
  if (trained == std::string::npos) return agent_label(policy, starts_with_groundtruth(0));  // also ", sampled actions"
  return agent_label(policy, starts_with_groundtruth(trained + std::strlen(kTrainedOnInfix))) +
         (starts_with_groundtruth(0) ? "_on_groundtruth" : "_on_predicted");
}

std::string format_number(const char* format, double value) {
  char b[128];
  std::snprintf(b, sizeof(b), format, value);
  return b;
}

ReportModel gather_report(const Registry& registry, const ReportRequest& req) {
  ReportModel model;
  model.title = "Depth-CUPRL report: " + req.runs_dir;
  model.runs_dir = req.runs_dir;
  model.registry_path = req.registry_path;
  model.source = req.registry_path + " and the episode files it names";
  model.written_at = utc_timestamp();
  model.revision = git_revision();
  const std::vector<Run> runs = runs_in_folder(registry, req.runs_dir);
  const NewestRuns newest = newest_runs(runs);
  model.problems = unfinished_runs(runs, newest);
  model.evaluations = gather_evaluations(registry, newest, req.map_episodes, model.problems);
  model.curves = gather_curves(registry, newest);
  gather_depth_evaluations(registry, newest, model);
  model.depth_training = depth_training_notes(newest);
  model.scale = scale_text(runs, newest, model.evaluations);
  model.results = results_tables(runs, model.evaluations);
  model.over_seeds = gather_seed_statistics(model.evaluations, model.curves);
  gather_runs_section(runs, model);
  return model;
}

}  // namespace dcuprl
