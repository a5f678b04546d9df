// The collect stage as a library call: fly random sequences through one or more worlds and write the
// sequences format, in blocks that survive an interrupt (DESIGN.md, data formats), recording the run in
// the registry. The executable `collect` is a thin CLI over run_collect().
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "collect/random_flight.h"
#include "core/blocks.h"
#include "core/sequences_io.h"

namespace dcuprl {

class Config;
class World;

struct CollectRequest {
  std::string world;  // name, path, procedural:S or procedural:S:N
  std::string out;
  std::string registry_path = "runs/registry.sqlite";
  uint64_t seed = 0;
  int64_t sequences = 0;
  int64_t length = 0;
  int shard_index = 0, shard_count = 1;
  bool resume = false;
};

struct CollectSettings {
  RandomFlightSpec flight;
  int block_sequences = 16;
  int deflate_level = 1;
};

CollectSettings read_collect_settings(const Config& config);

struct CollectSummary {
  int64_t sequences = 0, frames = 0, crashed = 0;
  double seconds = 0, frames_per_s = 0;
  std::string out, sha256;
  bool already_complete = false;
};

// Names the worlds of a --world argument: "procedural:S:N" expands to S..S+N-1.
std::vector<std::string> expand_world_names(const std::string& world_arg);

// One sequence: frames until a crash or `length`, from seeds derived from (run seed, global index).
Sequence fly_sequence(const World& world, const CollectSettings& settings, uint64_t run_seed, int64_t global_index,
                      int64_t length);

// `config_json`: the resolved configuration, stored in the file and checked on --resume.
CollectSummary run_collect(const CollectSettings& settings, const CollectRequest& request,
                           const std::string& config_json);

}  // namespace dcuprl
