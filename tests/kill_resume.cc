#include "kill_resume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "cli_runner.h"
#include "core/registry.h"

namespace dcuprl::testing {

namespace {

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

}  // namespace

std::string registry_dump(const std::string& registry_path, const std::string& dir, const std::set<std::string>& timing_keys) {
  const Registry registry(registry_path);
  std::vector<std::string> lines;
  auto add = [&](const std::string& tag, const std::string& sql, int key_column = -1) {
    for (const auto& row : registry.query(sql)) {
      if (key_column >= 0 && timing_keys.count(row[static_cast<size_t>(key_column)])) continue;
      std::string line = tag;
      for (const auto& v : row) line += " | " + v;
      lines.push_back(replace_all(line, dir, "<dir>"));
    }
  };
  add("run", "SELECT stage, name, status FROM runs");
  add("input", "SELECT r.stage, r.name, i.path, i.sha256 FROM run_inputs i JOIN runs r ON r.id = i.run_id");
  add("metric", "SELECT r.stage, m.step, m.key, m.value FROM metrics m JOIN runs r ON r.id = m.run_id", 2);
  for (const auto& row : registry.query("SELECT r.stage, a.kind, a.path, a.sha256, a.bytes FROM artifacts a JOIN runs r ON r.id = a.run_id")) {
    const bool timed = timing_keys.count(row[1]) > 0;  // a file holding a duration: its hash differs run to run
    lines.push_back(replace_all("artifact | " + row[0] + " | " + row[1] + " | " + row[2] + (timed ? "" : " | " + row[3] + " | " + row[4]),
                                dir, "<dir>"));
  }
  add("episode",
      "SELECT r.stage, e.episode, e.seed, e.success, e.crashed, e.steps, e.return, e.path_length_m, e.min_clearance_m "
      "FROM episodes e JOIN runs r ON r.id = e.run_id");
  add("depth", "SELECT r.stage, d.data, d.predictor, d.split, d.scaling, d.abs_rel, d.rmse FROM depth_metrics d "
               "JOIN runs r ON r.id = d.run_id");
  std::sort(lines.begin(), lines.end());  // duplicates stay: a duplicated row is a difference
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

int check_kill_at_every_rename(const std::string& name, const KillResumeStage& stage, int stride) {
  const std::string straight = fresh_dir(name + "_straight");
  if (stage.prepare) stage.prepare(straight);
  const CommandResult ref = run_tool(stage.program, stage.args(straight));
  EXPECT_EQ(ref.exit_code, 0) << ref.output;
  const std::string want_files = stage.outputs(straight);
  const std::string want_rows = registry_dump(straight + "/registry.sqlite", straight, stage.timing_keys);
  // Killed at the n-th pass of `point`, then resumed; false when the run finished without being killed.
  auto kill_and_resume = [&](const std::string& point, int n) {
    const std::string dir = fresh_dir(name + "_killed");
    if (stage.prepare) stage.prepare(dir);
    const CommandResult killed = run_tool_killed_at(stage.program, stage.args(dir), point, n);
    if (killed.exit_code == 0) return false;
    const std::string where = "killed at " + point + " " + std::to_string(n);
    EXPECT_EQ(killed.exit_code, 137) << where << ":\n" << killed.output;
    const CommandResult resumed = run_tool(stage.program, stage.args(dir) + stage.resume_flag);
    EXPECT_EQ(resumed.exit_code, 0) << where << ", then resumed:\n" << resumed.output;
    EXPECT_EQ(stage.outputs(dir), want_files) << where;
    EXPECT_EQ(registry_dump(dir + "/registry.sqlite", dir, stage.timing_keys), want_rows) << where;
    return true;
  };
  int n = 1, last_killed = 0;
  for (; !::testing::Test::HasFailure() && kill_and_resume("rename", n); n += stride) last_killed = n;
  if (::testing::Test::HasFailure()) return last_killed;
  // The straight run made between last_killed and n - 1 commits: the last one is tested whatever the stride,
  // and so is a kill just after it (the output complete, the registry row not yet finished).
  int commits = n - 1;
  while (commits > last_killed && !kill_and_resume("rename", commits)) --commits;
  if (commits > 0) {
    EXPECT_TRUE(kill_and_resume("renamed", commits)) << "no kill just after commit " << commits;
  }
  return commits;
}

}  // namespace dcuprl::testing
