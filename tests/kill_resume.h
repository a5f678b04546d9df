// The fault-injection check of issue 12, for any stage: the stage killed at each of its commits in turn
// (DCUPRL_KILL_AT=rename:n, n = 1, 2, ...), then resumed, must leave what an uninterrupted run leaves:
// the same files and the same registry rows (one run row finished, no duplicated or missing metric,
// artifact or episode row).
#pragma once
#include <functional>
#include <set>
#include <string>

namespace dcuprl::testing {

// The registry's rows as sorted text, `dir` written as <dir>, the metrics named in `timing_keys`
// (durations, rates) left out and so are the hashes of artifacts of a kind named there (files that hold
// a duration): two runs of the same work under different folders compare equal.
std::string registry_dump(const std::string& registry_path, const std::string& dir,
                          const std::set<std::string>& timing_keys = {});

struct KillResumeStage {
  std::string program;
  // The command line writing into `dir` (its registry at dir/registry.sqlite), and what a resume adds.
  std::function<std::string(const std::string& dir)> args;
  std::string resume_flag = " --resume";
  // Everything the outputs must agree on, as text (file hashes, CSV rows without timing columns, ...).
  std::function<std::string(const std::string& dir)> outputs;
  std::set<std::string> timing_keys;
  // Prepares a fresh run folder (inputs copied or linked in); default: nothing.
  std::function<void(const std::string& dir)> prepare;
};

// Runs the stage straight in <name>_straight, then for each n killed at its n-th rename and resumed in
// <name>_killed, comparing; every `stride`-th n (1 tests every commit). Returns the number of commits the
// straight run made (so a test can assert it covered them), failing the calling test on any difference.
int check_kill_at_every_rename(const std::string& name, const KillResumeStage& stage, int stride = 1);

}  // namespace dcuprl::testing
