#include "evaluate/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "collect/world.h"
#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/error.h"
#include "core/registry.h"
#include "evaluate/episodes_file.h"
#include "evaluate/statistics.h"
#include "evaluate/svg_plot.h"
#include "evaluate/episode_video.h"
#include "evaluate/world_outline.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dcuprl {

namespace {

const std::vector<std::string> kMethodOrder = {"depth_cuprl", "curl_depth", "curl_rgb", "sac_cnn_prio",
                                               "random",      "circle",     "stationary"};
const char* kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

int method_rank(const std::string& m) {
  auto it = std::find(kMethodOrder.begin(), kMethodOrder.end(), m);
  return static_cast<int>(it - kMethodOrder.begin());
}
bool is_baseline(const std::string& m) { return m == "random" || m == "circle" || m == "stationary"; }
// A method's name, marked where it flew ground-truth depth (the upper bound beside the same method on the
// network's depth): what tells the two apart in curves, maps and their file names.
std::string agent_label(const std::string& method, bool groundtruth) {
  return groundtruth ? method + "_groundtruth" : method;
}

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

struct Evaluation {
  const Run* run = nullptr;
  std::string episodes_path, policy, input, world, checkpoint;
  std::string label;  // agent_label: the policy, marked where it flew ground-truth depth
  EpisodesHeader header;
  std::vector<EpisodeRecord> records;
  EvalStats stats;
  std::string map_svg;
  std::vector<RenderedEpisode> videos;  // paths relative to the report folder
};

std::string fmt(const char* f, double v) {
  char b[128];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}
std::string pct(double v) { return fmt("%.1f", 100 * v); }
// The reward and network scale an rl_train run used, against the paper's.
std::string training_task(const json& config) {
  const json rl = config.value("rl", json::object());
  const json reward = rl.value("reward", json::object());
  const std::string kind = reward.value("kind", std::string());
  const double crash = reward.value("crash", -1.0);
  const double target = reward.value("speed_target_m_s", 0.0);
  const std::string pace = target > 0 ? "min(forward speed, " + fmt("%g", target) + " m/s) / " + fmt("%g", target) + " m/s" : "forward speed / maximum";
  std::string t = kind == "speed"      ? "reward 'speed' (the alive reward x " + pace + ", " + fmt("%g", crash) +
                                         " on a crash; not the paper's: hovering earns nothing)"
                  : kind == "coverage" ? "reward 'coverage' (the alive reward + a bonus a new cell, " + fmt("%g", crash) +
                                             " on a crash; not the paper's)"
                  : kind == "paper"    ? "the paper's reward (+0.01 a step alive, " + fmt("%g", crash) + " on a crash" +
                                             (crash == -1.0 ? ")" : "; paper -1)")
                                       : "the world's reward block (the shipped worlds': the paper's, +0.01 a step "
                                         "alive, -1 on a crash)";
  t += ", action repeat " + std::to_string(rl.value("action_repeat", 1)) + " (paper 1), observations " +
       std::to_string(rl.value("obs_size", 100)) + " px cropped to " + std::to_string(rl.value("crop", 84)) +
       " (paper 100 / 84), batch " + std::to_string(rl.value("batch_size", 128)) + " (paper code 128), hidden " +
       std::to_string(rl.value("hidden", 1024)) + " (paper 1024), initial temperature " +
       fmt("%g", rl.value("init_temperature", 0.1)) + " (paper 0.1)";
  return t;
}

// "rate % [lower, upper]" in percent.
std::string interval_text(double rate, const Interval& ci) {
  return pct(rate) + " [" + pct(ci.lo) + ", " + pct(ci.hi) + "]";
}

// Whether a registry run name is a path inside root (depth_eval names are "<model> on <data>").
bool inside(const std::string& name, const fs::path& root) {
  const std::string path = name.substr(0, name.find(" on "));
  const std::string a = fs::weakly_canonical(fs::absolute(path)).string(), r = fs::weakly_canonical(fs::absolute(root)).string();
  return a.size() > r.size() && a.compare(0, r.size(), r) == 0 && a[r.size()] == '/';
}

std::string safe_name(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

void write_text(const fs::path& path, const std::string& text, ReportResult& result) {
  write_file_atomically(path.string(), text);
  result.files.push_back(path.string());
}

// HTML and Markdown side by side: each table is written to both.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string html() const {
    std::ostringstream o;
    o << "<div class=\"scroll\"><table>\n<tr>";
    for (const auto& h : header) o << "<th>" << xml_escape(h) << "</th>";
    o << "</tr>\n";
    for (const auto& r : rows) {
      o << "<tr>";
      for (const auto& c : r) o << "<td>" << xml_escape(c) << "</td>";
      o << "</tr>\n";
    }
    o << "</table></div>\n";  // a wide table scrolls on its own, not the page
    return o.str();
  }
  std::string markdown() const {
    std::ostringstream o;
    o << "|";
    for (const auto& h : header) o << " " << h << " |";
    o << "\n|";
    for (size_t i = 0; i < header.size(); ++i) o << "---|";
    o << "\n";
    for (const auto& r : rows) {
      o << "|";
      for (const auto& c : r) o << " " << c << " |";
      o << "\n";
    }
    return o.str();
  }
};

std::string duration_of(const RunRecord& r) {
  std::tm a{}, b{};
  if (r.started_at.empty() || r.finished_at.empty()) return "";
  if (!strptime(r.started_at.c_str(), "%Y-%m-%dT%H:%M:%SZ", &a) || !strptime(r.finished_at.c_str(), "%Y-%m-%dT%H:%M:%SZ", &b)) return "";
  const double s = std::difftime(timegm(&b), timegm(&a));
  return s < 120 ? fmt("%.0f s", s) : fmt("%.1f min", s / 60);
}

}  // namespace

ReportResult write_report(const ReportRequest& req) {
  if (!fs::is_directory(req.runs_dir)) throw InputError("--runs " + req.runs_dir + ": no such folder");
  if (!fs::exists(req.registry_path)) throw InputError("--registry " + req.registry_path + ": no such file");
  if (req.out.empty()) throw InputError("--out is required");
  Registry registry(req.registry_path);
  ReportResult result;
  const fs::path out = req.out;
  fs::create_directories(out);

  // Every run inside the folder; the newest row of each (stage, name) is the one whose results count.
  std::vector<Run> runs;
  for (const RunRecord& r : registry.runs()) {
    if (r.stage == "pipeline" ? fs::weakly_canonical(fs::absolute(r.name)) != fs::weakly_canonical(fs::absolute(req.runs_dir))
                              : !inside(r.name, req.runs_dir)) {
      continue;
    }
    Run run{r, json::object()};
    try {
      run.config = json::parse(r.config_json.empty() ? "{}" : r.config_json);
    } catch (const json::exception&) {
    }
    runs.push_back(std::move(run));
  }
  std::map<std::pair<std::string, std::string>, const Run*> newest;
  for (const Run& r : runs) {
    auto& slot = newest[{r.rec.stage, r.rec.name}];
    if (!slot || slot->rec.id < r.rec.id) slot = &r;
  }
  for (const Run& r : runs) {
    if (r.rec.status == "finished") continue;
    const Run* n = newest[{r.rec.stage, r.rec.name}];
    std::string msg = r.rec.stage + " run #" + std::to_string(r.rec.id) + " (" + r.rec.name + ") is " +
                      (r.rec.status.empty() ? "without status" : r.rec.status);
    if (n != &r) msg += "; superseded by run #" + std::to_string(n->rec.id) + " (" + n->rec.status + ")";
    result.problems.push_back(msg);
  }

  // Evaluations: counts from the registry's episode rows, trajectories and motion measures from the files.
  std::vector<Evaluation> evals;
  std::map<std::string, std::shared_ptr<const World>> worlds;
  std::map<std::string, std::vector<std::array<double, 4>>> outlines;
  // A shard that `evaluate merge` joined is counted in the merged evaluation, not again on its own.
  std::set<int64_t> merged_shards;
  for (const auto& row : registry.query("SELECT i.input_run_id FROM run_inputs i JOIN runs m ON m.id = i.run_id "
                                        "JOIN runs s ON s.id = i.input_run_id WHERE m.stage = 'evaluate' AND s.stage = 'evaluate'")) {
    merged_shards.insert(std::stoll(row.at(0)));
  }
  for (const auto& [key, run] : newest) {
    if (key.first != "evaluate" || merged_shards.count(run->rec.id)) continue;
    Evaluation e;
    e.run = run;
    for (const ArtifactRecord& a : registry.artifacts(run->rec.id)) {
      if (a.kind == "episodes") e.episodes_path = a.path;
    }
    e.policy = run->field("policy");
    e.world = run->field("world");
    e.input = run->field("input");
    e.label = agent_label(e.policy, e.input == kGroundTruthDepthInput);
    e.checkpoint = run->field("checkpoint");
    const std::vector<EpisodeRow> rows = registry.episodes(run->rec.id);
    if (e.episodes_path.empty() || !fs::exists(e.episodes_path)) {
      result.problems.push_back("evaluate run #" + std::to_string(run->rec.id) + " (" + run->rec.name + "): no episodes file" +
                                (e.episodes_path.empty() ? "" : " (" + e.episodes_path + " is missing)") + "; " +
                                std::to_string(rows.size()) + " episode rows in the registry");
    } else {
      EpisodesReader reader(e.episodes_path);
      e.header = reader.header();
      // Trajectories only where the map draws them: the first map_episodes, and every crash's last pose.
      for (int64_t k : reader.episode_indices()) {
        EpisodeRecord r = reader.read(k, false);
        if (e.records.size() < static_cast<size_t>(req.map_episodes) || r.outcome.crashed) r = reader.read(k, true);
        e.records.push_back(std::move(r));
      }
      if (rows.size() != e.records.size()) {
        result.problems.push_back(e.episodes_path + ": " + std::to_string(e.records.size()) + " episodes, but the registry holds " +
                                  std::to_string(rows.size()) + " rows for run #" + std::to_string(run->rec.id));
      }
      if (e.policy.empty()) e.policy = e.header.policy, e.world = e.header.world, e.input = e.header.input;
    }
    std::vector<EpisodeOutcome> outcomes;
    for (const auto& r : e.records) outcomes.push_back(r.outcome);
    e.stats = summarize(outcomes, e.header.dt_s > 0 ? e.header.dt_s : 0.2);
    evals.push_back(std::move(e));
  }
  std::sort(evals.begin(), evals.end(), [](const Evaluation& a, const Evaluation& b) {
    return std::make_tuple(a.world, method_rank(a.policy), a.policy) < std::make_tuple(b.world, method_rank(b.policy), b.policy);
  });
  result.evaluations = static_cast<int>(evals.size());

  // Maps: obstacles at flight altitude, a sample of trajectories, every crash point; CSV of the crashes.
  for (Evaluation& e : evals) {
    if (e.records.empty()) continue;
    auto& w = worlds[e.world];
    auto& walls = outlines[e.world];
    if (!w) w = World::load(e.world), walls = obstacle_outline(*w, w->spec().vehicle.altitude_m);
    MapFigure fig;
    fig.title = e.label + " on " + e.world + ": " + std::to_string(std::min<size_t>(e.records.size(), static_cast<size_t>(req.map_episodes))) +
                " of " + std::to_string(e.records.size()) + " episodes";
    fig.walls = walls;
    std::string crash_csv = "episode,seed,x,y,step,obstacle\n";
    for (size_t i = 0; i < e.records.size(); ++i) {
      const EpisodeRecord& r = e.records[i];
      const auto& p = r.trace.pose;
      if (p.size() < 4) continue;
      if (i < static_cast<size_t>(req.map_episodes)) {
        MapPath path;
        path.color = r.outcome.crashed ? "#ff7f0e" : "#2ca02c";
        for (size_t k = 0; k + 4 <= p.size(); k += 4) path.points.push_back({p[k], p[k + 1]});
        fig.paths.push_back(std::move(path));
        fig.starts.push_back({p[0], p[1]});
      }
      if (r.outcome.crashed) {
        const double x = p[p.size() - 4], y = p[p.size() - 3];
        fig.crashes.push_back({x, y});
        crash_csv += std::to_string(r.episode) + "," + std::to_string(r.outcome.seed) + "," + fmt("%.4f", x) + "," + fmt("%.4f", y) +
                     "," + std::to_string(r.outcome.steps) + "," + r.crash_obstacle + "\n";
      }
    }
    const std::string base = "map_" + safe_name(e.world) + "_" + safe_name(e.label);
    e.map_svg = base + ".svg";
    write_text(out / e.map_svg, map_svg(fig), result);
    write_text(out / (base + "_crashes.csv"), crash_csv, result);
  }

  // Videos of the first success and the first crash of each evaluation (the map alone where no frames were kept).
  for (Evaluation& e : evals) {
    if (!req.videos || e.records.empty()) continue;
    EpisodeRenderRequest r;
    r.episodes = e.episodes_path;
    const std::string folder = "videos/" + safe_name(e.world) + "_" + safe_name(e.label);
    r.out_dir = (out / folder).string();
    try {
      for (RenderedEpisode v : render_episodes(r)) {
        v.path = folder + "/" + fs::path(v.path).filename().string();
        v.poster = folder + "/" + fs::path(v.poster).filename().string();
        result.files.push_back((out / v.path).string());
        result.files.push_back((out / v.poster).string());
        e.videos.push_back(std::move(v));
      }
    } catch (const std::exception& ex) {
      result.problems.push_back(e.episodes_path + ": no videos: " + ex.what());
    }
  }

  // Learning curves per world: moving average of the training return, periodic evaluation return.
  std::map<std::string, std::vector<const Run*>> training;  // world -> rl_train runs
  std::map<std::string, std::set<std::string>> seeds;       // method@world -> training seeds
  for (const auto& [key, run] : newest) {
    if (key.first != "rl_train") continue;
    training[run->field("world")].push_back(run);
    seeds[run->training_label() + "@" + run->field("world")].insert(run->field("seed"));
  }
  std::vector<std::pair<std::string, std::string>> curve_files;  // world, svg
  for (auto& [world, list] : training) {
    std::sort(list.begin(), list.end(), [](const Run* a, const Run* b) { return method_rank(a->field("method")) < method_rank(b->field("method")); });
    std::vector<PlotSeries> series;
    std::string csv = "method,seed,series,step,value\n";
    for (size_t k = 0; k < list.size(); ++k) {
      const Run* r = list[k];
      const std::string id = std::to_string(r->rec.id), method = r->training_label();
      PlotSeries train{method + " train", kColors[k % 8], {}, {}, false, false};
      PlotSeries eval{method + " eval", kColors[k % 8], {}, {}, true, true};
      std::vector<double> returns;
      for (const auto& row : registry.query("SELECT step, value FROM metrics WHERE run_id = " + id +
                                            " AND key = 'train_return' ORDER BY step")) {
        train.x.push_back(std::stod(row[0]));
        returns.push_back(std::stod(row[1]));
      }
      train.y = moving_average(returns, 10);
      for (size_t i = 0; i < train.x.size(); ++i) {
        csv += method + "," + r->field("seed") + ",train_return," + fmt("%.0f", train.x[i]) + "," + fmt("%.6g", returns[i]) + "\n";
      }
      for (const auto& row : registry.query("SELECT step, value FROM metrics WHERE run_id = " + id +
                                            " AND key = 'eval_mean_return' ORDER BY step")) {
        eval.x.push_back(std::stod(row[0]));
        eval.y.push_back(std::stod(row[1]));
        csv += method + "," + r->field("seed") + ",eval_mean_return," + row[0] + "," + row[1] + "\n";
      }
      series.push_back(std::move(train));
      series.push_back(std::move(eval));
    }
    const std::string base = "curves_" + safe_name(world);
    write_text(out / (base + ".svg"),
               line_plot_svg("Return during training on " + world, "environment step", "episode return", series),
               result);
    write_text(out / (base + ".csv"), csv, result);
    curve_files.push_back({world, base + ".svg"});
  }

  // Depth quality.
  Table depth{{"run", "data", "predictor", "split", "scaling", "AbsRel", "SqRel", "RMSE", "RMSE log", "d<1.25", "d<1.25^2", "d<1.25^3"}, {}};
  std::vector<std::string> depth_images;
  for (const auto& [key, run] : newest) {
    if (key.first != "depth_eval") continue;
    const std::string id = std::to_string(run->rec.id);
    for (const auto& r : registry.query("SELECT data, predictor, split, scaling, abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3 "
                                        "FROM depth_metrics WHERE run_id = " + id)) {
      std::vector<std::string> row{"#" + id};
      for (size_t c = 0; c < r.size(); ++c) row.push_back(c < 4 ? r[c] : fmt("%.3f", std::stod(r[c])));
      depth.rows.push_back(row);
    }
    for (const ArtifactRecord& a : registry.artifacts(run->rec.id)) {
      if (a.kind != "depth_samples" || !fs::exists(a.path)) continue;
      const std::string name = "depth_samples_" + id + fs::path(a.path).extension().string();
      fs::copy_file(a.path, out / name, fs::copy_options::overwrite_existing);
      result.files.push_back((out / name).string());
      depth_images.push_back(name);
    }
  }

  // What trained the depth network: the paper's objective alone, or with a declared addition.
  std::vector<std::string> depth_training;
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
    note += supervision > 0 ? fmt(" + ground-truth depth term, weight %g (not in the paper)", supervision) : ", no depth labels";
    depth_training.push_back(note);
  }

  // The scale of the runs behind the report, against the paper's.
  std::set<std::string> profiles, revisions, tasks;
  int64_t rl_steps = -1, eval_episodes = -1, eval_limit = -1;
  size_t max_seeds = 0;
  for (const auto& [k, s] : seeds) max_seeds = std::max(max_seeds, s.size());
  for (const Run& r : runs) {
    if (r.config.contains("profile") && r.config["profile"].is_string()) profiles.insert(r.config["profile"].get<std::string>());
    if (!r.rec.git_rev.empty()) revisions.insert(r.rec.git_rev);
    if (r.rec.stage == "rl_train" && r.config.contains("rl") && r.config["rl"].contains("steps")) rl_steps = r.config["rl"]["steps"];
    if (r.rec.stage == "rl_train") tasks.insert(training_task(r.config));
  }
  for (const Evaluation& e : evals) {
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

  // Per-world result tables.
  std::map<std::string, std::string> agent_seed;  // rl_train folder -> training seed
  for (const auto& [key, run] : newest) {
    if (key.first == "rl_train") agent_seed[fs::weakly_canonical(fs::absolute(key.second)).string()] = run->field("seed");
  }
  std::map<std::string, Table> tables;
  for (const Evaluation& e : evals) {
    Table& t = tables[e.world];
    if (t.header.empty()) {
      t.header = {"method", "input", "training seed", "checkpoint", "episodes", "success", "crash", "success rate % [Wilson 95%]", "moving success",
                  "moving success % [Wilson 95%]",
                  "mean path m", "mean speed m/s", "net displacement m", "cells visited", "note"};
    }
    const EvalStats& s = e.stats;
    std::string note = is_baseline(e.policy) ? "baseline, no training" : "";
    if (s.hovering) note += std::string(note.empty() ? "" : "; ") + "hovering (mean speed < 0.05 m/s)";
    const std::string shard = e.run->field("shard");
    if (!shard.empty() && shard != "0/1") note += std::string(note.empty() ? "" : "; ") + "shard " + shard;
    if (e.run->rec.status != "finished") note += std::string(note.empty() ? "" : "; ") + "run " + e.run->rec.status;
    if (e.records.empty()) note += std::string(note.empty() ? "" : "; ") + "no episodes";
    const std::string agent = e.run->field("agent");
    const auto seed = agent.empty() ? agent_seed.end() : agent_seed.find(fs::weakly_canonical(fs::absolute(agent)).string());
    t.rows.push_back({e.policy, e.input, seed == agent_seed.end() ? "-" : seed->second, e.checkpoint.empty() ? "-" : e.checkpoint,
                      std::to_string(s.episodes),
                      std::to_string(s.successes), std::to_string(s.crashes),
                      interval_text(s.success_rate, s.success_ci),
                      std::to_string(s.moving_successes), interval_text(s.moving_success_rate, s.moving_success_ci), fmt("%.2f", s.mean_path_m), fmt("%.3f", s.mean_speed_m_s),
                      fmt("%.2f", s.mean_net_displacement_m), fmt("%.1f", s.mean_cells), note});
  }
  for (auto& [world, t] : tables) {
    std::string csv;
    for (size_t i = 0; i < t.header.size(); ++i) csv += (i ? "," : "") + std::string("\"") + t.header[i] + "\"";
    csv += "\n";
    for (const auto& r : t.rows) {
      for (size_t i = 0; i < r.size(); ++i) csv += (i ? "," : "") + std::string("\"") + r[i] + "\"";
      csv += "\n";
    }
    write_text(out / ("results_" + safe_name(world) + ".csv"), csv, result);
  }

  Table run_table{{"id", "stage", "name", "status", "started", "finished", "duration", "seed", "git revision"}, {}};
  for (const Run& r : runs) {
    run_table.rows.push_back({std::to_string(r.rec.id), r.rec.stage, r.rec.name, r.rec.status, r.rec.started_at, r.rec.finished_at,
                              duration_of(r.rec), r.field("seed"), r.rec.git_rev});
  }

  // index.html
  std::ostringstream h, m;
  const std::string title = "Depth-CUPRL report: " + req.runs_dir;
  h << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>"
    << xml_escape(title) << "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em}"
    << "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:3px 7px;font-size:13px}"
    << "th{background:#f0f0f0}.problem{background:#fde2e2;border:1px solid #d62728;padding:0.5em 1em}"
    << "img{max-width:100%;border:1px solid #ddd;margin:4px}pre{font-size:11px;background:#f7f7f7;overflow-x:auto}"
    << ".scroll{overflow-x:auto;max-width:100%}"
    << "figure.video{display:inline-block;vertical-align:top;margin:4px 8px 12px 0;max-width:420px;font-size:12px}"
    << "figure.video img{width:416px;margin:0}</style>\n"
    << "</head>\n<body>\n<h1>" << xml_escape(title) << "</h1>\n<p>" << xml_escape(scale.str()) << "</p>\n<p>Written "
    << xml_escape(utc_timestamp()) << " by evaluate " << xml_escape(git_revision()) << " from " << xml_escape(req.registry_path)
    << " and the episode files it names. Success: the step limit reached without a crash. Moving success: a success with a "
       "path of at least 10 m (the reward pays for staying alive, so hovering can score 100%).</p>\n";
  m << "# " << title << "\n\n" << scale.str() << "\n\nWritten " << utc_timestamp() << " from " << req.registry_path
    << ". Success: the step limit reached without a crash; moving success: a success with a path >= 10 m.\n\n";
  if (!result.problems.empty()) {
    h << "<div class=\"problem\"><p><b>" << result.problems.size() << " problem(s): these runs did not finish or their files are "
      << "missing; numbers from them are incomplete.</b></p>\n<ul>\n";
    m << "**" << result.problems.size() << " problem(s):** these runs did not finish or their files are missing.\n\n";
    for (const auto& p : result.problems) {
      h << "<li>" << xml_escape(p) << "</li>\n";
      m << "- " << p << "\n";
    }
    h << "</ul></div>\n";
    m << "\n";
  }
  if (tables.empty()) {
    h << "<p>No evaluations in this folder.</p>\n";
    m << "No evaluations in this folder.\n\n";
  }
  for (const auto& [world, t] : tables) {
    h << "<h2>Results on " << xml_escape(world) << "</h2>\n" << t.html() << "<p>CSV: <a href=\"results_" << safe_name(world)
      << ".csv\">results_" << safe_name(world) << ".csv</a></p>\n";
    m << "## Results on " << world << "\n\n" << t.markdown() << "\nCSV: results_" << safe_name(world) << ".csv\n\n";
  }
  if (!curve_files.empty()) {
    h << "<h2>Learning curves</h2>\n";
    m << "## Learning curves\n\n";
    for (const auto& [world, svg] : curve_files) {
      const std::string csv = svg.substr(0, svg.size() - 4) + ".csv";
      h << "<p><img src=\"" << svg << "\" alt=\"learning curves on " << xml_escape(world) << "\"/><br/>Solid: return of the "
        << "training episodes (stochastic policy; moving average of 10 episodes, plotted at the step each ended); dashed with "
        << "dots: mean return of the periodic deterministic evaluation (10 fixed seeds). CSV: <a href=\"" << csv << "\">" << csv
        << "</a></p>\n";
      m << "![learning curves on " << world << "](" << svg << ")\n\nSolid: training episodes (moving average of 10); dashed: "
           "periodic deterministic evaluation. CSV: " << csv << "\n\n";
    }
  }
  h << "<h2>Trajectory maps</h2>\n";
  m << "## Trajectory maps\n\n";
  for (const Evaluation& e : evals) {
    if (e.map_svg.empty()) continue;
    const std::string csv = e.map_svg.substr(0, e.map_svg.size() - 4) + "_crashes.csv";
    h << "<p><img src=\"" << e.map_svg << "\" alt=\"" << xml_escape(e.label + " on " + e.world) << "\"/><br/>Crash points: <a href=\""
      << csv << "\">" << csv << "</a></p>\n";
    m << "![" << e.label << " on " << e.world << "](" << e.map_svg << ") (crash points: " << csv << ")\n\n";
    for (const RenderedEpisode& v : e.videos) {
      const std::string what = (v.role == "crash" ? "first crash" : v.role == "success" ? "first success" : "episode") +
                               std::string(", episode ") + std::to_string(v.episode) + (v.camera ? "" : " (map only: no frames stored)");
      h << "<figure class=\"video\"><a href=\"" << v.path << "\"><img src=\"" << v.poster << "\" alt=\"" << xml_escape(e.label + " on " + e.world + ": " + what)
        << "\"/></a><figcaption>" << xml_escape(e.label + " on " + e.world + ", " + what) << ": <a href=\"" << v.path << "\">video</a> ("
        << v.frames << " frames at " << fmt("%.3g", v.fps) << " frames/s, real time; still: its last frame)</figcaption></figure>\n";
      m << "- " << e.label << " on " << e.world << ", " << what << ": [video](" << v.path << "), still ![" << what << "](" << v.poster << ")\n";
    }
    if (!e.videos.empty()) m << "\n";
  }
  h << "<h2>Depth quality</h2>\n";
  m << "## Depth quality\n\n";
  for (const std::string& note : depth_training) {
    h << "<p>" << xml_escape(note) << "</p>\n";
    m << note << "\n\n";
  }
  if (depth.rows.empty()) {
    h << "<p>No depth evaluation in this folder.</p>\n";
    m << "No depth evaluation in this folder.\n\n";
  } else {
    h << depth.html();
    m << depth.markdown() << "\n";
  }
  for (const auto& img : depth_images) {
    h << "<p>Sample frames, each row RGB | ground truth | prediction:<br/><img src=\"" << img << "\" alt=\"depth samples\"/></p>\n";
    m << "Sample frames (RGB | ground truth | prediction): ![depth samples](" << img << ")\n\n";
  }
  h << "<h2>Runs</h2>\n" << run_table.html() << "<p>Revisions: ";
  for (const auto& r : revisions) h << xml_escape(r) << " ";
  h << "</p>\n<h3>Configurations</h3>\n";
  for (const Run& r : runs) {
    h << "<details><summary>#" << r.rec.id << " " << xml_escape(r.rec.stage + " " + r.rec.name) << "</summary><pre>"
      << xml_escape(r.config.dump(1)) << "</pre></details>\n";
  }
  h << "</body>\n</html>\n";
  m << "## Runs\n\n" << run_table.markdown() << "\nConfigurations of every run: index.html.\n";
  result.index_html = (out / "index.html").string();
  result.summary_md = (out / "summary.md").string();
  write_text(result.index_html, h.str(), result);
  write_text(result.summary_md, m.str(), result);
  return result;
}

}  // namespace dcuprl
