// `evaluate run` as a library call: N deterministic episodes of one policy in one world, seeds derived from
// (evaluation seed, global episode index), run in waves of `batch` env instances with batched depth and
// policy inference, committed in blocks <out>/episodes.h5.d/block_NNNN.h5 (resumable) and assembled into
// <out>/episodes.h5; every episode also becomes a registry row, and <out>/summary.json holds the counts.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "collect/world_spec.h"
#include "depth_train/depth_model.h"
#include "depth_train/precision.h"
#include "evaluate/statistics.h"

namespace dcuprl {

class Config;

struct EvaluationSettings {
  int batch = 16;                 // network batch (fixed, padded) = env instances, 2 x with overlap
  bool overlap = false;           // two waves of `batch` instances: one renders while the other's networks run
  int block_episodes = 50;        // episodes per resumable block file
  int64_t max_episode_steps = 0;  // 0: the world's limit (the paper: 1000)
  int frames_episodes = 0;        // store RGB and observation frames of the first K episodes
  int64_t episodes = 1000;        // default of --episodes
  RewardEdit reward_edit;         // the profile's rl.reward over the world's (the agents' training task)
  Precision precision = Precision::fp32;  // evaluate.precision: the depth network's and the agent's trunk (resolved)
  DepthGraph depth_graph = DepthGraph::eager;  // depth.inference_graph: how the depth network runs
  bool sampled_actions = false;   // evaluate.actions: mean (the paper's evaluation) | sampled (as in training)
};
EvaluationSettings read_evaluation_settings(const Config& config);  // keys evaluate.*

struct EvaluationRequest {
  std::string agent, policy;  // exactly one of them
  std::string checkpoint = "last", depth_source;  // depth_source "": as the agent was trained
  std::string world = "stage1", out, registry_path = "runs/registry.sqlite", device = "cpu";
  uint64_t seed = 7;
  int64_t episodes = 1000;
  int64_t episode = -1;  // >= 0: only this global episode, alone, to <out>/episode_K.h5 with frames
  int shard_index = 0, shard_count = 1;
  bool resume = false;
};

struct EvaluationSummary {
  EvalStats stats;
  std::string out, policy, input, world;
  int64_t first_episode = 0, end_episode = 0, run_id = 0;
  double seconds = 0, steps_per_s = 0;
  bool already_complete = false;
};

uint64_t evaluation_episode_seed(uint64_t eval_seed, int64_t episode);

EvaluationSummary run_evaluation(const EvaluationSettings& settings, const EvaluationRequest& request, const std::string& config_json);

// Joins the shard folders of one evaluation into `out` (episodes.h5, summary.json, one registry run).
EvaluationSummary merge_evaluations(const std::vector<std::string>& shard_dirs, const std::string& out,
                              const std::string& registry_path);

std::string format_evaluation_summary(const EvaluationSummary& summary);

}  // namespace dcuprl
