#include "evaluate/results_parts.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/build_info.h"
#include "core/error.h"
#include "depth_train/eval_table.h"
#include "evaluate/eval_summary.h"
#include "evaluate/report_seeds.h"
#include "rl_train/rl_trainer.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dcuprl {

namespace {

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot read");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not JSON (" + e.what() + ")");
  }
}

// "stage1 seeds 1, 2; stage2 seed 1"
std::string plan_text(const json& part) {
  std::string text;
  for (const auto& [world, seeds] : part.items()) {
    text += (text.empty() ? "" : "; ") + world + (seeds.size() == 1 ? " seed " : " seeds ");
    for (size_t i = 0; i < seeds.size(); ++i) text += (i ? ", " : "") + seeds[i].dump();
  }
  return text;
}

struct Part {
  fs::path dir;
  json manifest;
  int number = 0;
};

Part read_part(const fs::path& dir) {
  Part p{dir, read_json(dir / "manifest.json"), 0};
  const std::string file = (dir / "manifest.json").string();
  const json& m = p.manifest;
  if (!m.is_object() || m.value("format", "") != kResultsPartFormat || m.value("version", 0) != 1) {
    throw InputError(file + ": format: expected " + kResultsPartFormat + " version 1");
  }
  for (const char* field : {"profile", "part", "plan", "revision", "machine", "started", "finished", "wall_s", "agents", "evaluations"}) {
    if (!m.contains(field)) throw InputError(file + ": " + field + ": missing");
  }
  if (!m["part"].is_number_integer() || !m["plan"].is_array() || m["part"].get<int>() < 1 ||
      m["part"].get<size_t>() > m["plan"].size()) {
    throw InputError(file + ": part: expected a number within the plan's " + std::to_string(m["plan"].size()) + " parts");
  }
  p.number = m["part"].get<int>();
  return p;
}

// An agent's learning curve from its eval.csv and episodes.csv (step,episode,return,...).
AgentCurve read_curve(const fs::path& agent_dir, const json& agent) {
  const std::string method = agent.at("method"), source = agent.at("depth_source");
  AgentCurve c;
  c.label = agent_label(method, source == "groundtruth");
  c.seed = agent.at("seed").dump();
  for (const EvalPoint& p : read_learning_curve((agent_dir / "eval.csv").string())) {
    c.eval_mean_return.push_back({p.step, p.mean_return});
    c.eval_successes.push_back({p.step, static_cast<double>(p.successes)});
    c.eval_episodes = p.episodes;
  }
  std::ifstream episodes(agent_dir / "episodes.csv");
  std::string line;
  std::getline(episodes, line);  // header
  while (std::getline(episodes, line)) {
    std::stringstream row(line);
    std::string step, episode, ret;
    if (std::getline(row, step, ',') && std::getline(row, episode, ',') && std::getline(row, ret, ',')) {
      c.train_return.push_back({std::stoll(step), std::stod(ret)});
    }
  }
  return c;
}

std::string hours(double seconds) { return format_number("%.2f h", seconds / 3600); }

// The kind of a job: its name without the training seed ("rl_train_stage1_curl_rgb_seed2" ->
// "rl_train_stage1_curl_rgb"), so that a kind's row spans the seeds.
std::string job_kind(const std::string& job) {
  static const std::regex seed("_seed[0-9]+");
  return std::regex_replace(job, seed, "");
}

int stage_rank(const std::string& kind) {
  static const std::vector<std::string> stages = {"collect_", "depth_", "rl_train_", "evaluate_"};
  for (size_t i = 0; i < stages.size(); ++i) {
    if (kind.rfind(stages[i], 0) == 0) return static_cast<int>(i);
  }
  return static_cast<int>(stages.size());
}

// Seconds by kind of job over the parts' jobs_s. A job's name is unique to its run within the plan, so a
// name in several parts (the collection and depth jobs every part depends on) is counted once.
ReportTable job_times_table(const std::vector<Part>& parts) {
  std::map<std::string, double> seconds_of_job;
  for (const Part& p : parts) {
    const json jobs = p.manifest.value("jobs_s", json::object());
    if (!jobs.is_object()) throw InputError((p.dir / "manifest.json").string() + ": jobs_s: expected an object of seconds");
    for (const auto& [job, seconds] : jobs.items()) {
      if (!seconds.is_number()) throw InputError((p.dir / "manifest.json").string() + ": jobs_s: " + job + ": expected seconds");
      seconds_of_job.emplace(job, seconds.get<double>());
    }
  }
  std::map<std::string, std::vector<double>> by_kind;
  for (const auto& [job, seconds] : seconds_of_job) by_kind[job_kind(job)].push_back(seconds);
  std::vector<std::string> kinds;
  for (const auto& [kind, _] : by_kind) kinds.push_back(kind);
  std::stable_sort(kinds.begin(), kinds.end(), [](const std::string& a, const std::string& b) { return stage_rank(a) < stage_rank(b); });
  ReportTable t;
  t.header = {"job", "runs", "median s", "min s", "max s", "total s"};
  for (const std::string& kind : kinds) {
    std::vector<double> s = by_kind[kind];
    std::sort(s.begin(), s.end());
    const size_t n = s.size();
    const double median = n % 2 ? s[n / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
    double total = 0;
    for (double x : s) total += x;
    t.rows.push_back({kind, std::to_string(n), format_number("%.0f", median), format_number("%.0f", s.front()),
                      format_number("%.0f", s.back()), format_number("%.0f", total)});
  }
  return t;
}

// The held-out depth metrics of each depth model the parts were trained on (a part's depth/eval.txt, the
// first part of each model's sha256): the report's depth table without the registry.
void gather_depth_tables(const std::vector<Part>& parts, ReportModel& model) {
  model.depth.header = depth_metrics_header();
  std::set<std::string> models;
  for (const Part& p : parts) {
    const fs::path file = p.dir / "depth" / "eval.txt";
    if (!fs::exists(file) || !models.insert(p.manifest.value("depth_model_sha256", "")).second) continue;
    std::ifstream in(file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const EvalTable table = parse_eval_table(text, file.string());
    const std::string run = "part " + std::to_string(p.number);
    for (const EvalRow& r : table.rows) {
      std::vector<std::string> row{run, "held-out", r.predictor, r.split, r.scaling};
      const DepthErrors& e = r.errors;
      for (double v : {e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2, e.a3}) row.push_back(format_number("%.3f", v));
      model.depth.rows.push_back(row);
    }
    for (const std::string& note : table.notes) model.depth_notes.push_back(run + ": " + note + ".");
  }
}

}  // namespace

ReportModel gather_parts(const std::vector<std::string>& part_dirs) {
  if (part_dirs.empty()) throw InputError("no part folders given");
  std::vector<Part> parts;
  for (const std::string& d : part_dirs) parts.push_back(read_part(d));
  std::sort(parts.begin(), parts.end(), [](const Part& a, const Part& b) { return a.number < b.number; });
  const json plan = parts.front().manifest["plan"];
  const std::string profile = parts.front().manifest["profile"];
  std::set<int> present;
  for (const Part& p : parts) {
    if (p.manifest["plan"] != plan || p.manifest["profile"] != profile) {
      throw InputError((p.dir / "manifest.json").string() + ": plan: not the plan of " + (parts.front().dir / "manifest.json").string());
    }
    if (!present.insert(p.number).second) throw InputError((p.dir / "manifest.json").string() + ": part " + std::to_string(p.number) + " given twice");
    if (p.manifest.value("rl_set", json::array()) != parts.front().manifest.value("rl_set", json::array())) {
      throw InputError((p.dir / "manifest.json").string() + ": rl_set: not the settings of " + (parts.front().dir / "manifest.json").string());
    }
  }
  std::string rl_set;
  for (const auto& v : parts.front().manifest.value("rl_set", json::array())) rl_set += (rl_set.empty() ? "" : ", ") + v.get<std::string>();

  ReportModel model;
  model.title = "Depth-CUPRL results: " + profile + ", " + std::to_string(parts.size()) + " of " + std::to_string(plan.size()) + " parts";
  model.written_at = utc_timestamp();
  model.revision = git_revision();
  model.source = "the result parts (manifest.json, summary.json and eval.csv files; no episode files)";
  for (size_t k = 0; k < plan.size(); ++k) {
    if (!present.count(static_cast<int>(k + 1))) {
      model.problems.push_back("part " + std::to_string(k + 1) + " of " + std::to_string(plan.size()) + " (" + plan_text(plan[k]) +
                               ") is missing: not run yet, or its folder not given");
    }
  }
  model.runs.header = {"part", "worlds and training seeds", "revision", "machine", "started", "finished", "wall time", "job time",
                       "depth model sha256"};
  std::map<std::string, WorldCurves> curves;
  std::set<std::string> revisions, depth_models;
  double wall = 0, jobs = 0;
  int64_t episodes = -1;
  for (const Part& p : parts) {
    const json& m = p.manifest;
    const double part_jobs = m.value("job_s", 0.0);
    wall += m["wall_s"].get<double>(), jobs += part_jobs;
    const std::string depth = m.value("depth_model_sha256", "");
    // A part resumed in a later session: its wall time is the sum of its sittings, not finished - started.
    const size_t sittings = m.contains("sittings") && m["sittings"].is_array() ? m["sittings"].size() : 1;
    std::string wall_text = hours(m["wall_s"].get<double>());
    if (sittings > 1) wall_text += " in " + std::to_string(sittings) + " sittings";
    model.runs.rows.push_back({std::to_string(p.number), plan_text(plan[p.number - 1]), m["revision"], m["machine"], m["started"],
                               m["finished"], wall_text, hours(part_jobs), depth.substr(0, 12)});
    revisions.insert(m["revision"].get<std::string>());
    if (!depth.empty()) depth_models.insert(depth);
    for (const auto& name : m["evaluations"]) {
      const EvalSummaryFile f = read_eval_summary((p.dir / "eval" / name.get<std::string>() / "summary.json").string());
      ReportEvaluation e;
      e.run_id = static_cast<int64_t>(model.evaluations.size()) + 1;
      e.policy = f.policy, e.input = f.input, e.world = f.world;
      e.label = evaluation_label(f.policy, f.input);
      if (f.training.known) e.training_seed = std::to_string(f.training.seed);
      e.header.checkpoint = f.checkpoint;
      e.stats = f.stats;
      episodes = std::max<int64_t>(episodes, f.stats.episodes);
      model.evaluations.push_back(std::move(e));
    }
    for (const auto& [name, agent] : m["agents"].items()) {
      const std::string world = agent.at("world");
      WorldCurves& c = curves[world];
      c.world = world;
      c.agents.push_back(read_curve(p.dir / "rl" / name, agent));
    }
  }
  std::stable_sort(model.evaluations.begin(), model.evaluations.end(), [](const ReportEvaluation& a, const ReportEvaluation& b) {
    return std::make_tuple(a.world, method_rank(a.policy), a.label) < std::make_tuple(b.world, method_rank(b.policy), b.label);
  });
  std::map<std::string, ReportTable> tables;
  for (const ReportEvaluation& e : model.evaluations) {
    ReportTable& t = tables[e.world];
    if (t.header.empty()) t.header = results_header();
    t.rows.push_back(results_row(e, e.header.checkpoint, {}));
  }
  for (auto& [world, table] : tables) model.results.push_back({world, std::move(table), ""});
  for (auto& [world, c] : curves) {
    std::set<int64_t> counts;
    for (const AgentCurve& a : c.agents) counts.insert(a.eval_episodes);
    c.eval_episodes.assign(counts.begin(), counts.end());
    model.curves.push_back(std::move(c));
  }
  model.over_seeds = gather_seed_statistics(model.evaluations, model.curves);
  model.job_times = job_times_table(parts);
  gather_depth_tables(parts, model);
  model.revisions.assign(revisions.begin(), revisions.end());
  std::ostringstream scale;
  scale << "Profile: " << profile << " (reduced from the paper's scale: see assets/configs/" << profile << ".yaml). Parts present: "
        << parts.size() << " of " << plan.size() << "; their wall time " << hours(wall) << ", the jobs' time " << hours(jobs)
        << ". Test episodes per evaluation: " << episodes << " (paper 1,000).";
  if (!rl_set.empty()) scale << " On top of the profile, every agent's rl_train: " << rl_set << ".";
  if (depth_models.size() > 1) scale << " The parts' depth models differ (" << depth_models.size() << " sha256s): see Runs.";
  model.scale = scale.str();
  return model;
}

ReportResult write_parts_report(const std::vector<std::string>& part_dirs, const std::string& out) {
  if (out.empty()) throw InputError("--out is required");
  ReportModel model = gather_parts(part_dirs);
  fs::create_directories(out);
  ReportRequest req;
  req.out = out;
  req.videos = false;
  return write_report_files(model, req);
}

}  // namespace dcuprl
