// The fault-injection check of issue 12, for any stage: the stage killed at each of its commits in turn
// (DCUPRL_KILL_AT=rename:n, n = 1, 2, ...), then resumed, must leave what an uninterrupted run leaves:
// the same files and the same registry rows (one run row finished, no duplicated or missing metric,
// artifact or episode row).
#pragma once
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace dcuprl::testing {

// The registry's rows as sorted text, `dir` written as <dir>, the metrics named in `timing_keys`
// (durations, rates) left out and so are the hashes of artifacts of a kind named there (files that hold
// a duration): two runs of the same work under different folders compare equal.
std::string registry_dump(const std::string& registry_path, const std::string& dir,
                          const std::set<std::string>& timing_keys = {});

// The names in a folder, sorted, one a line: what a check compares to find leftovers.
std::string folder_listing(const std::string& dir);

struct KillResumeStage {
  std::string program;
  // The command line writing into `dir`, without --registry (added here), and what a resume adds.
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

// The stage writing into a small tmpfs (`bytes`; the registry outside it) fails with exit 1 naming the
// folder, its registry row `failed`, and none of `final_outputs` (paths under the folder) exists; the same
// folder grown to 1 GiB, --resume gives what an uninterrupted run gives. With `read_only` the folder is
// a read-only mount instead and the resume is not tried. Skipped where mounting is not allowed (not root).
void check_full_disk(const std::string& name, const KillResumeStage& stage, int64_t bytes,
                     const std::vector<std::string>& final_outputs, bool read_only = false);

}  // namespace dcuprl::testing
