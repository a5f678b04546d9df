// summary.json, format dcuprl.eval_summary version 1: what one evaluation folder says of itself (policy,
// input, world, checkpoint, evaluation seed, what trained the agent, the statistics). Small, so that a
// results folder of many evaluations can be kept, and read back, without their episode files.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "evaluate/statistics.h"

namespace dcuprl {

inline constexpr const char* kEvalSummaryFormat = "dcuprl.eval_summary";

nlohmann::json stats_json(const EvalStats& s);

// What trained the agent of an evaluation (all empty or 0 for a baseline, and in summaries written before
// the field existed).
struct TrainingOrigin {
  std::string method, depth_source, world;
  uint64_t seed = 0;
  int64_t step = 0;
  bool known = false;
};

struct EvalSummaryFile {
  std::string policy, input, world, agent, checkpoint;
  uint64_t eval_seed = 0;
  TrainingOrigin training;
  EvalStats stats;
};

// InputError naming the file and the field for anything that is not a version-1 summary.
EvalSummaryFile read_eval_summary(const std::string& path);

}  // namespace dcuprl
