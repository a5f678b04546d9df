// The episodes format (DESIGN.md): HDF5 "dcuprl.episodes" v1, one group /episode_NNNNNN per global episode
// index with pose [T+1,7] (x y z qw qx qy qz, world from body), action [T,2], reward [T], clearance [T+1]
// and attrs seed, success, crashed, steps, return, path_length_m, min_clearance_m, net_displacement_m,
// cells_visited, crash_obstacle; frames (rgb [T,H,W,3], observation [T,C,S,S]: the newest frame of each stack,
// C 1 for depth, 3 for RGB) for the first K episodes on
// request. The root carries what produced them: world, policy, checkpoint, seeds, step limit, config.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rl_train/episode_runner.h"

namespace dcuprl {

constexpr const char* kEpisodesFormat = "dcuprl.episodes";
constexpr int64_t kEpisodesVersion = 1;

// EpisodesHeader::input of an agent that flew the simulator's depth (the upper bound).
inline constexpr char kGroundTruthDepthInput[] = "ground-truth depth";
// Between the frames an agent flew and those it trained on, where they differ ("ground-truth depth, trained on
// predicted depth": the same policy with perfect depth, what its depth network costs it).
inline constexpr char kTrainedOnInfix[] = ", trained on ";

struct EpisodesHeader {
  std::string world, world_sha256;
  std::string policy;       // method name (depth_cuprl, ...) or baseline (random, circle, stationary)
  std::string input;        // predicted depth | kGroundTruthDepthInput | RGB | none [kTrainedOnInfix ...]
  std::string agent;        // agent folder ("" for baselines)
  std::string checkpoint;   // last | best | STEP, with the step it resolved to
  std::string config_json;  // evaluation settings and the agent's configuration
  std::string created_by;   // git revision
  uint64_t seed = 0;        // evaluation seed
  int64_t max_steps = 0;    // episode step limit
  int64_t episodes_total = 0;  // of the whole evaluation (all shards)
  double dt_s = 0;           // seconds between recorded steps: the control period x action_repeat
  int64_t action_repeat = 1;  // control periods per recorded step (the policy's decision); steps count decisions
  std::string precision = "fp32";  // evaluate.precision the networks ran in (files before it: fp32)
  int image_width = 0, image_height = 0, obs_channels = 0, obs_size = 0;
};

struct EpisodeRecord {
  int64_t episode = 0;  // global index
  EpisodeOutcome outcome;
  std::string crash_obstacle;  // mesh name, "" without a crash
  EpisodeTrace trace;
};

// Written as <path>.partial and renamed.
// Both headers describe the same evaluation (world and its hash, policy, agent, checkpoint, seed, step
// limit, input, action repeat, precision): its blocks, shards and replays may be joined.
bool same_evaluation(const EpisodesHeader& a, const EpisodesHeader& b);

void write_episodes(const std::string& path, const EpisodesHeader& header, const std::vector<EpisodeRecord>& episodes);

class EpisodesReader {
 public:
  explicit EpisodesReader(const std::string& path);  // InputError for another format or version
  ~EpisodesReader();
  const EpisodesHeader& header() const { return header_; }
  const std::vector<int64_t>& episode_indices() const { return indices_; }
  // with_trace: pose, action, reward, clearance; with_frames: also rgb and observation when stored.
  EpisodeRecord read(int64_t episode, bool with_trace, bool with_frames = false) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  EpisodesHeader header_;
  std::vector<int64_t> indices_;
};

// Joins episode files (blocks or shards) of one evaluation into `out`, copying groups without re-encoding.
// The parts must share world, policy, seed and step limit, and hold distinct episodes.
// keep_frames (when given) says which episodes keep their rgb and observation frames; others lose them.
void join_episodes(const std::vector<std::string>& parts, const std::string& out,
                   const std::function<bool(int64_t episode)>& keep_frames = nullptr);

std::string episode_group_name(int64_t episode);

}  // namespace dcuprl
