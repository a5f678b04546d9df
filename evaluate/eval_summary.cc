#include "evaluate/eval_summary.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

using nlohmann::json;

namespace dcuprl {

json stats_json(const EvalStats& s) {
  return json{{"episodes", s.episodes},
              {"successes", s.successes},
              {"crashes", s.crashes},
              {"moving_successes", s.moving_successes},
              {"success_rate", s.success_rate},
              {"crash_rate", s.crash_rate},
              {"success_ci95", {s.success_ci.lo, s.success_ci.hi}},
              {"moving_success_rate", s.moving_success_rate},
              {"moving_success_ci95", {s.moving_success_ci.lo, s.moving_success_ci.hi}},
              {"mean_return", s.mean_return},
              {"mean_steps", s.mean_steps},
              {"mean_path_m", s.mean_path_m},
              {"mean_speed_m_s", s.mean_speed_m_s},
              {"mean_net_displacement_m", s.mean_net_displacement_m},
              {"mean_cells_visited", s.mean_cells},
              {"hovering", s.hovering}};
}

namespace {

EvalStats stats_from(const json& j) {
  EvalStats s;
  s.episodes = j.at("episodes");
  s.successes = j.at("successes");
  s.crashes = j.at("crashes");
  s.moving_successes = j.at("moving_successes");
  s.success_rate = j.at("success_rate");
  s.crash_rate = j.at("crash_rate");
  s.success_ci = {j.at("success_ci95").at(0), j.at("success_ci95").at(1)};
  s.moving_success_rate = j.at("moving_success_rate");
  s.moving_success_ci = {j.at("moving_success_ci95").at(0), j.at("moving_success_ci95").at(1)};
  s.mean_return = j.at("mean_return");
  s.mean_steps = j.at("mean_steps");
  s.mean_path_m = j.at("mean_path_m");
  s.mean_speed_m_s = j.at("mean_speed_m_s");
  s.mean_net_displacement_m = j.at("mean_net_displacement_m");
  s.mean_cells = j.at("mean_cells_visited");
  s.hovering = j.at("hovering");
  return s;
}

}  // namespace

EvalSummaryFile read_eval_summary(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the evaluation summary");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kEvalSummaryFormat || j.value("version", 0) != 1) {
    throw InputError(path + ": format: expected " + kEvalSummaryFormat + " version 1");
  }
  const char* field = "policy";
  try {
    EvalSummaryFile f;
    f.policy = j.at(field);
    f.input = j.at(field = "input");
    f.world = j.at(field = "world");
    f.agent = j.at(field = "agent");
    f.checkpoint = j.at(field = "checkpoint");
    f.eval_seed = j.at(field = "seed");
    field = "training";
    if (j.contains("training") && j["training"].is_object()) {
      const json& t = j["training"];
      f.training = {t.at("method"), t.at("depth_source"), t.at("world"), t.at("seed"), t.at("step"), true};
    }
    f.stats = stats_from(j.at(field = "stats"));
    return f;
  } catch (const json::exception& e) {
    throw InputError(path + ": " + field + ": missing or malformed (" + e.what() + ")");
  }
}

}  // namespace dcuprl
