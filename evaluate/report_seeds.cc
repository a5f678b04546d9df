#include "evaluate/report_seeds.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <tuple>

#include <nlohmann/json.hpp>

using nlohmann::json;

namespace dcuprl {

namespace {

bool is_integer(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

// Seeds in numeric order where both are integers ("2" before "10"), else as text.
bool seed_less(const std::string& a, const std::string& b) {
  const bool na = is_integer(a), nb = is_integer(b);
  if (na && nb) return std::make_tuple(a.size(), a) < std::make_tuple(b.size(), b);
  return std::make_tuple(!na, a) < std::make_tuple(!nb, b);
}

RunScores seed_scores(const std::vector<SeedScore>& seeds, double SeedScore::*value) {
  RunScores scores;
  for (const SeedScore& s : seeds) scores.push_back({s.*value});
  return scores;
}

// "58.3 [25.0, 100.0]": a fraction's estimate and interval in percent.
std::string percent_text(const IntervalEstimate& e) {
  const auto p = [](double v) { return format_number("%.1f", 100 * v); };
  return p(e.estimate) + " [" + p(e.ci.lo) + ", " + p(e.ci.hi) + "]";
}

std::string number_text(const char* format, const IntervalEstimate& e) {
  return format_number(format, e.estimate) + " [" + format_number(format, e.ci.lo) + ", " + format_number(format, e.ci.hi) + "]";
}

std::string group_name(const SeedGroup& g) { return g.label + " (" + g.input + ")"; }

template <class T>
using BySeed = std::map<std::string, T, decltype(&seed_less)>;

void fill_group_statistics(SeedGroup& g, const BootstrapOptions& options) {
  if (g.seeds.size() < 2) return;
  g.success = stratified_bootstrap_interval(seed_scores(g.seeds, &SeedScore::success_rate), Aggregate::iqm, options);
  g.moving_success = stratified_bootstrap_interval(seed_scores(g.seeds, &SeedScore::moving_success_rate), Aggregate::iqm, options);
  g.speed_m_s = stratified_bootstrap_interval(seed_scores(g.seeds, &SeedScore::mean_speed_m_s), Aggregate::iqm, options);
  g.path_m = stratified_bootstrap_interval(seed_scores(g.seeds, &SeedScore::mean_path_m), Aggregate::iqm, options);
}

ReportTable seed_table(const std::vector<SeedGroup>& groups) {
  ReportTable t;
  const std::string ci = " [" + format_number("%g", 100 * kBootstrapConfidence) + "% CI]";
  t.header = {"method", "input", "training seeds", "success % IQM" + ci, "moving success % IQM" + ci, "mean speed m/s IQM" + ci,
              "mean path m IQM" + ci, "moving success % per seed",
              std::string("P(") + kImprovementReference + " improves), moving success" + ci};
  for (const SeedGroup& g : groups) {
    if (g.seeds.size() < 2) continue;
    std::string per_seed;
    for (const SeedScore& s : g.seeds) {
      per_seed += (per_seed.empty() ? "" : ", ") + s.seed + ": " + format_number("%.1f", 100 * s.moving_success_rate);
    }
    t.rows.push_back({g.label, g.input, std::to_string(g.seeds.size()), percent_text(g.success), percent_text(g.moving_success),
                      number_text("%.3f", g.speed_m_s), number_text("%.2f", g.path_m), per_seed,
                      g.has_improvement ? number_text("%.2f", g.improvement) : "-"});
  }
  return t;
}

// Each training label's seeds with a periodic evaluation, their success fraction as IQM with its band.
void fill_curves(WorldSeeds& w, const WorldCurves& c) {
  std::vector<std::string> labels;
  std::map<std::string, BySeed<SeedCurve>> by_label;
  for (const AgentCurve& a : c.agents) {
    if (a.eval_successes.empty()) continue;
    if (a.eval_episodes <= 0) {
      w.notes.push_back("learning curve of " + a.label + " seed " + a.seed +
                        ": no episode count of its periodic evaluation (rl.eval_episodes); left out");
      continue;
    }
    if (!by_label.count(a.label)) labels.push_back(a.label), by_label.emplace(a.label, BySeed<SeedCurve>(&seed_less));
    SeedCurve curve;
    for (const MetricPoint& p : a.eval_successes) curve[p.step] = p.value / static_cast<double>(a.eval_episodes);
    by_label.at(a.label).emplace(a.seed, std::move(curve));  // of two agents of one seed, the first (method order)
  }
  for (const std::string& label : labels) {
    const auto& seeds = by_label.at(label);
    if (seeds.size() < 2) continue;
    SeedCurveBand band{label, {}, {}};
    std::vector<SeedCurve> curves;
    for (const auto& [seed, curve] : seeds) band.seeds.push_back(seed), curves.push_back(curve);
    band.band = iqm_learning_curve(curves, {kReportBootstrapSeed, kBootstrapReplicates, kBootstrapConfidence});
    w.curves.push_back(std::move(band));
  }
}

json interval_json(const IntervalEstimate& e) { return {{"estimate", e.estimate}, {"lo", e.ci.lo}, {"hi", e.ci.hi}}; }

// A seed as the configuration holds it: a number stays a number.
json seed_json(const std::string& seed) {
  try {
    const json v = json::parse(seed);
    if (v.is_number()) return v;
  } catch (const json::exception&) {
  }
  return seed;
}

}  // namespace

std::vector<WorldSeeds> gather_seed_statistics(const std::vector<ReportEvaluation>& evaluations, const std::vector<WorldCurves>& curves) {
  std::map<std::string, WorldSeeds> worlds;
  // The evaluations of trained agents by world, method order, label and input, then seed.
  std::map<std::tuple<std::string, int, std::string, std::string>, BySeed<const ReportEvaluation*>> groups;
  for (const ReportEvaluation& e : evaluations) {
    if (is_baseline(e.policy)) continue;
    WorldSeeds& w = worlds[e.world];
    w.world = e.world;
    const std::string what = e.label + " (" + e.input + ", evaluate run #" + std::to_string(e.run_id) + ")";
    if (e.training_seed.empty()) {
      w.notes.push_back(what + ": its agent has no rl_train run in this folder, so no training seed; left out");
      continue;
    }
    if (e.stats.episodes == 0) {
      w.notes.push_back(what + ": no episodes; left out");
      continue;
    }
    auto key = std::make_tuple(e.world, method_rank(e.policy), e.label, e.input);
    auto group = groups.try_emplace(key, &seed_less).first;
    const ReportEvaluation*& slot = group->second[e.training_seed];
    if (slot) {
      const ReportEvaluation* older = slot->run_id < e.run_id ? slot : &e;
      w.notes.push_back(older->label + " (" + older->input + ", evaluate run #" + std::to_string(older->run_id) +
                        "): an older evaluation of training seed " + e.training_seed + "; left out");
      if (older == slot) slot = &e;
    } else {
      slot = &e;
    }
  }
  const BootstrapOptions options{kReportBootstrapSeed, kBootstrapReplicates, kBootstrapConfidence};
  for (const auto& [key, seeds] : groups) {
    WorldSeeds& w = worlds[std::get<0>(key)];
    SeedGroup g;
    g.label = std::get<2>(key);
    g.input = std::get<3>(key);
    for (const auto& [seed, e] : seeds) {
      g.policy = e->policy;
      const EvalStats& s = e->stats;
      g.seeds.push_back({seed, e->run_id, s.episodes, s.success_rate, s.moving_success_rate, s.mean_speed_m_s, s.mean_path_m});
    }
    fill_group_statistics(g, options);
    w.groups.push_back(std::move(g));
  }
  for (auto& [world, w] : worlds) {
    const auto reference = std::find_if(w.groups.begin(), w.groups.end(), [](const SeedGroup& g) {
      return g.label == kImprovementReference && g.seeds.size() >= 2;
    });
    for (SeedGroup& g : w.groups) {
      if (reference == w.groups.end() || &g == &*reference || g.seeds.size() < 2) continue;
      g.has_improvement = true;
      g.improvement = probability_of_improvement_interval(seed_scores(reference->seeds, &SeedScore::moving_success_rate),
                                                          seed_scores(g.seeds, &SeedScore::moving_success_rate), options);
    }
    const bool shown = std::any_of(w.groups.begin(), w.groups.end(), [](const SeedGroup& g) { return g.seeds.size() >= 2; });
    for (const SeedGroup& g : w.groups) {
      if (g.seeds.size() == 1 && shown) {
        w.notes.push_back(group_name(g) + ": one training seed (" + g.seeds[0].seed + "), no statistics over seeds");
      }
    }
    w.table = seed_table(w.groups);
  }
  for (const WorldCurves& c : curves) {
    WorldSeeds& w = worlds[c.world];
    w.world = c.world;
    fill_curves(w, c);
  }
  std::vector<WorldSeeds> out;
  for (auto& [world, w] : worlds) out.push_back(std::move(w));
  return out;
}

ReportTable paper_table_one() {
  ReportTable t;
  t.header = {"method (the paper's name)", "input", "env 1 (stage1) success", "env 2 (stage2) success"};
  t.rows = {{"curl_depth (CURL (Depth))", "depth", "1000/1000 (100%)", "936/1000 (93.6%)"},
            {"curl_rgb (CURL (Classic))", "RGB", "856/1000 (85.6%)", "553/1000 (55.3%)"},
            {"sac_cnn_prio (SAC (CNN prio.))", "depth", "1000/1000 (100%)", "822/1000 (82.2%)"},
            {"depth_cuprl (Depth-CUPRL)", "depth", "1000/1000 (100%)", "992/1000 (99.2%)"}};
  return t;
}

std::string results_json(const ReportModel& model) {
  json worlds = json::array();
  for (const WorldSeeds& w : model.over_seeds) {
    json groups = json::array();
    for (const SeedGroup& g : w.groups) {
      json per_seed = json::array();
      for (const SeedScore& s : g.seeds) {
        per_seed.push_back({{"seed", seed_json(s.seed)}, {"evaluate_run", s.run_id}, {"episodes", s.episodes},
                            {"success_rate", s.success_rate}, {"moving_success_rate", s.moving_success_rate},
                            {"mean_speed_m_s", s.mean_speed_m_s}, {"mean_path_m", s.mean_path_m}});
      }
      json iqm = nullptr, improvement = nullptr;
      if (g.seeds.size() >= 2) {
        iqm = {{"success_rate", interval_json(g.success)}, {"moving_success_rate", interval_json(g.moving_success)},
               {"mean_speed_m_s", interval_json(g.speed_m_s)}, {"mean_path_m", interval_json(g.path_m)}};
      }
      if (g.has_improvement) {
        improvement = interval_json(g.improvement);
        improvement["x"] = kImprovementReference;
        improvement["score"] = "moving_success_rate";
      }
      groups.push_back({{"label", g.label}, {"policy", g.policy}, {"input", g.input}, {"seeds", g.seeds.size()},
                        {"per_seed", per_seed}, {"iqm", iqm}, {"probability_of_improvement", improvement}});
    }
    json bands = json::array();
    for (const SeedCurveBand& c : w.curves) {
      json seeds = json::array(), estimate = json::array(), lo = json::array(), hi = json::array();
      for (const std::string& s : c.seeds) seeds.push_back(seed_json(s));
      for (const IntervalEstimate& e : c.band.iqm) estimate.push_back(e.estimate), lo.push_back(e.ci.lo), hi.push_back(e.ci.hi);
      bands.push_back({{"label", c.label}, {"seeds", seeds}, {"score", "eval_successes / rl.eval_episodes"}, {"steps", c.band.steps},
                       {"iqm", estimate}, {"lo", lo}, {"hi", hi}});
    }
    worlds.push_back({{"world", w.world}, {"groups", groups}, {"learning_curves", bands}, {"notes", w.notes}});
  }
  const json out = {
      {"written_at", model.written_at},
      {"revision", model.revision},
      {"runs_dir", model.runs_dir},
      {"statistics",
       {{"aggregate", "IQM: scipy.stats.trim_mean(scores, 0.25) over training seeds"},
        {"interval", "stratified bootstrap (rliable), percentile method, quantiles by linear interpolation (numpy's default)"},
        {"probability_of_improvement", "Mann-Whitney P(x > y) + P(x = y) / 2, stratified independent bootstrap"},
        {"confidence", kBootstrapConfidence},
        {"replicates", kBootstrapReplicates},
        {"seed", kReportBootstrapSeed}}},
      {"worlds", worlds}};
  return out.dump(1) + "\n";
}

}  // namespace dcuprl
