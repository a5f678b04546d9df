// An evaluation episode's record as the tests build them: index, seed (100 + index), length and how it ended.
#pragma once
#include <cstdint>
#include <string>

#include "evaluate/episodes_file.h"

namespace dcuprl::testing {

inline EpisodeRecord episode_record(int64_t k, int64_t steps, bool crashed, const std::string& crash_obstacle) {
  EpisodeRecord r;
  r.episode = k;
  r.outcome.seed = 100 + static_cast<uint64_t>(k);
  r.outcome.steps = steps;
  r.outcome.crashed = crashed;
  r.outcome.success = !crashed;
  r.crash_obstacle = crashed ? crash_obstacle : "";
  return r;
}

}  // namespace dcuprl::testing
