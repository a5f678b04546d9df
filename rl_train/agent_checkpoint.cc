#include "rl_train/agent_checkpoint.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/sha256.h"
#include "rl_train/rl_trainer.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dcuprl {

FrameKind agent_frame_kind(const MethodSpec& method, const std::string& depth_source) {
  if (depth_source != "model" && depth_source != "groundtruth") {
    throw InputError("--depth-source " + depth_source + ": expected model or groundtruth");
  }
  if (method.rgb) return FrameKind::rgb;
  return depth_source == "groundtruth" ? FrameKind::groundtruth_depth : FrameKind::predicted_depth;
}

void write_checkpoint_state(const std::string& dir, const std::string& agent_dir, const AgentIdentity& a,
                            const json& train_state) {
  json j{{"format", kRlCheckpointFormat}, {"version", kRlCheckpointVersion}, {"method", a.method}, {"world", a.world},
         {"seed", a.seed}, {"depth_source", a.depth_source}, {"state", train_state},
         {"max_episode_steps", a.max_episode_steps}, {"action_repeat", a.action_repeat},
         {"obs_size", a.obs_size}, {"crop", a.crop}, {"config", json::parse(a.config_json)}};
  if (!a.depth_model.empty()) {
    j["depth_model"] = fs::relative(fs::absolute(a.depth_model), fs::absolute(agent_dir)).string();
    j["depth_model_sha256"] = a.depth_model_sha256;
  }
  write_file_atomically(dir + "/state.json", j.dump(1));
}

AgentIdentity read_checkpoint_state(const std::string& agent_dir, json* train_state) {
  const fs::path state_path = fs::path(agent_dir) / "checkpoint" / "state.json";
  std::ifstream in(state_path);
  if (!in) throw InputError(state_path.string() + ": cannot be read");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(state_path.string() + ": not valid JSON (" + e.what() + ")");
  }
  AgentIdentity a;
  try {
    if (j.at("format") != kRlCheckpointFormat || j.at("version") != kRlCheckpointVersion) {
      throw InputError(state_path.string() + ": format " + j.at("format").dump() + " version " + j.at("version").dump() +
                       ", expected \"" + kRlCheckpointFormat + "\" version " + std::to_string(kRlCheckpointVersion));
    }
    a.method = j.at("method");
    a.world = j.at("world");
    a.depth_source = j.at("depth_source");
    a.seed = j.at("seed");
    a.max_episode_steps = j.at("max_episode_steps");
    a.action_repeat = j.value("action_repeat", 1);  // written since the action repeat exists; before it, 1
    a.obs_size = j.at("obs_size");
    a.crop = j.at("crop");
    a.config_json = j.at("config").dump();
    if (j.contains("depth_model")) {
      a.depth_model = (fs::path(agent_dir) / j.at("depth_model").get<std::string>()).lexically_normal().string();
      a.depth_model_sha256 = j.at("depth_model_sha256");
    }
    if (train_state) *train_state = j.at("state");
  } catch (const json::exception& e) {
    throw InputError(state_path.string() + ": missing or malformed field (" + e.what() + ")");
  }
  return a;
}

void write_best_step(const std::string& dir, int64_t step) {
  write_file_atomically(dir + "/step.txt", std::to_string(step) + "\n");
}

namespace {

int64_t read_best_step(const fs::path& best) {
  std::ifstream in(best / "step.txt");
  int64_t step = -1;
  if (!(in >> step)) return -1;
  return step;
}

}  // namespace

AgentCheckpoint resolve_agent_checkpoint(const std::string& agent_dir, const std::string& which) {
  const fs::path dir = agent_dir, state_path = dir / "checkpoint" / "state.json";
  if (!fs::is_directory(dir)) throw InputError("--agent " + agent_dir + ": no such folder");
  if (!fs::exists(state_path)) {
    throw InputError(agent_dir + ": no checkpoint (" + state_path.string() + " is missing); train the agent with rl_train "
                     "--out " + agent_dir + " first");
  }
  AgentCheckpoint c;
  json train_state;
  static_cast<AgentIdentity&>(c) = read_checkpoint_state(agent_dir, &train_state);
  c.agent_dir = agent_dir;
  try {
    c.step = train_state.at("step");
  } catch (const json::exception& e) {
    throw InputError(state_path.string() + ": missing or malformed field (" + e.what() + ")");
  }
  const int64_t best_step = read_best_step(dir / "best");
  if (which == "last") {
    c.weights_dir = (dir / "checkpoint").string();
    c.label = "last (step " + std::to_string(c.step) + ")";
  } else if (which == "best") {
    if (best_step < 0) throw InputError(agent_dir + ": no best checkpoint (best/step.txt is missing)");
    c.weights_dir = (dir / "best").string();
    c.step = best_step;
    c.label = "best (step " + std::to_string(best_step) + ")";
  } else {
    int64_t step = -1;
    try {
      step = std::stoll(which);
    } catch (const std::exception&) {
      throw InputError("--checkpoint " + which + ": expected last, best or a step number");
    }
    if (step == c.step) {
      c.weights_dir = (dir / "checkpoint").string();
    } else if (step == best_step) {
      c.weights_dir = (dir / "best").string();
    } else {
      throw InputError("--checkpoint " + which + ": " + agent_dir + " keeps the last checkpoint (step " + std::to_string(c.step) +
                       ") and the best (step " + std::to_string(best_step) + ") only");
    }
    c.step = step;
    c.label = "step " + std::to_string(step);
  }
  return c;
}

std::string agent_depth_model(const AgentCheckpoint& c, FrameKind kind) {
  if (kind != FrameKind::predicted_depth) return "";
  if (c.depth_model.empty()) {
    throw InputError(c.agent_dir + ": trained on ground-truth depth; pass --depth-source groundtruth or retrain on a model");
  }
  if (!fs::exists(c.depth_model)) {
    throw InputError(c.agent_dir + "/checkpoint/state.json: depth_model " + c.depth_model + " does not exist");
  }
  const std::string sha = sha256_file(c.depth_model);
  if (sha != c.depth_model_sha256) {
    throw InputError(c.depth_model + ": sha256 " + sha.substr(0, 12) + " does not match the depth model the agent was trained "
                     "on (depth_model_sha256 " + c.depth_model_sha256.substr(0, 12) + " in " + c.agent_dir +
                     "/checkpoint/state.json)");
  }
  return c.depth_model;
}

}  // namespace dcuprl
