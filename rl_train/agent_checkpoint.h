// The agent checkpoint, format dcuprl.rl_checkpoint version 1 (DESIGN.md): an rl_train folder keeps
// checkpoint/ (the agent's weights and optimizers, replay.h5, state.json) and best/ (weights, step.txt).
// state.json says what the agent is (method, world, observation sizes, the depth model by relative path
// and sha256, the training config) and where training stands (the trainer's own counters, opaque here).
// rl_train writes it and evaluate reads it through this one module: fields, checks and the choice of the
// agent's frames (RGB, predicted or ground-truth depth) live only here.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "rl_train/observation_source.h"

namespace dcuprl {

struct MethodSpec;

inline constexpr const char* kRlCheckpointFormat = "dcuprl.rl_checkpoint";
inline constexpr int kRlCheckpointVersion = 1;

// What training fixes about an agent: written once per checkpoint, checked on resume and by evaluate.
struct AgentIdentity {
  std::string method, world, depth_source;  // depth_source: model | groundtruth
  uint64_t seed = 0;
  int64_t max_episode_steps = 0;
  int action_repeat = 1, obs_size = 0, crop = 0;
  std::string config_json;                      // the training config (what evaluate rebuilds the agent from)
  std::string depth_model, depth_model_sha256;  // absolute or cwd-relative path; "" when not predicted depth
};

// The agent's frames: RGB for an RGB method, else depth from the model or the renderer's ground truth.
// InputError naming --depth-source for anything but model | groundtruth.
FrameKind agent_frame_kind(const MethodSpec& method, const std::string& depth_source);

// Writes <dir>/state.json for an agent folder `agent_dir` (dir is the checkpoint being written, e.g. its
// .partial): the depth model is stored relative to agent_dir, so that the folders move together.
void write_checkpoint_state(const std::string& dir, const std::string& agent_dir, const AgentIdentity& agent,
                            const nlohmann::json& train_state);

// <agent_dir>/checkpoint/state.json (depth_model resolved against agent_dir): InputError naming the file
// for a wrong format or version and for a missing or malformed field. train_state, when not null,
// receives the trainer's counters.
AgentIdentity read_checkpoint_state(const std::string& agent_dir, nlohmann::json* train_state = nullptr);

// best/step.txt: the training step of the weights in best/ (written into the checkpoint being written, dir).
void write_best_step(const std::string& dir, int64_t step);

// What evaluate needs of an rl_train folder: the agent and which of its weights.
struct AgentCheckpoint : AgentIdentity {
  std::string agent_dir, weights_dir;  // weights_dir: checkpoint/ or best/
  std::string label;                   // e.g. "last (step 3000)"
  int64_t step = 0;                    // the training step of those weights
};

// which: last | best | STEP. InputError naming the folder or file for a missing or unusable checkpoint.
AgentCheckpoint resolve_agent_checkpoint(const std::string& agent_dir, const std::string& which);

// The depth model an agent observing `kind` needs ("" unless predicted depth): InputError when the agent
// was trained on ground truth, the file is missing, or its sha256 is not the one the agent was trained on.
std::string agent_depth_model(const AgentCheckpoint& checkpoint, FrameKind kind);

}  // namespace dcuprl
