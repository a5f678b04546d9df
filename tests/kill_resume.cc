#include "kill_resume.h"

#include <gtest/gtest.h>

#include <sys/mount.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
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

std::string folder_listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += n + "\n";
  return out;
}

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
  const auto args = [&](const std::string& dir) { return stage.args(dir) + " --registry " + dir + "/registry.sqlite"; };
  const CommandResult ref = run_tool(stage.program, args(straight));
  EXPECT_EQ(ref.exit_code, 0) << ref.output;
  const std::string want_files = stage.outputs(straight);
  const std::string want_rows = registry_dump(straight + "/registry.sqlite", straight, stage.timing_keys);
  // Killed at the n-th pass of `point`, then resumed; false when the run finished without being killed.
  auto kill_and_resume = [&](const std::string& point, int n) {
    const std::string dir = fresh_dir(name + "_killed");
    if (stage.prepare) stage.prepare(dir);
    const CommandResult killed = run_tool_killed_at(stage.program, args(dir), point, n);
    if (killed.exit_code == 0) return false;
    const std::string where = "killed at " + point + " " + std::to_string(n);
    EXPECT_EQ(killed.exit_code, 137) << where << ":\n" << killed.output;
    const CommandResult resumed = run_tool(stage.program, args(dir) + stage.resume_flag);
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

void check_full_disk(const std::string& name, const KillResumeStage& stage, int64_t bytes,
                     const std::vector<std::string>& final_outputs, bool read_only) {
  const std::string top = fresh_dir(name), disk = top + "/disk", registry = top + "/registry.sqlite";
  std::filesystem::create_directories(disk);
  const std::string options = "size=" + std::to_string(bytes);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", read_only ? MS_RDONLY : 0, options.c_str()) != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs at " << disk << " (" << std::strerror(errno) << "): run as root";
  }
  struct Unmount {
    std::string path;
    ~Unmount() { ::umount2(path.c_str(), MNT_DETACH); }
  } unmount{disk};
  const std::string args = stage.args(disk) + " --registry " + registry;
  if (stage.prepare) stage.prepare(disk);
  const CommandResult failed = run_tool(stage.program, args);
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_NE(failed.output.find(disk + "/"), std::string::npos) << "the error names no path under " << disk << ":\n" << failed.output;
  EXPECT_EQ(failed.output.find("terminate called"), std::string::npos) << failed.output;
  const auto rows = Registry(registry).runs();
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back().status, "failed");
  for (const std::string& f : final_outputs) EXPECT_FALSE(std::filesystem::exists(disk + "/" + f)) << f << " after a failed write";
  if (read_only) return;

  const std::string straight = fresh_dir(name + "_straight");
  if (stage.prepare) stage.prepare(straight);
  const CommandResult ref = run_tool(stage.program, stage.args(straight) + " --registry " + top + "/straight.sqlite");
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  ASSERT_EQ(::mount("tmpfs", disk.c_str(), "tmpfs", MS_REMOUNT, "size=1073741824"), 0) << std::strerror(errno);
  const CommandResult resumed = run_tool(stage.program, args + stage.resume_flag);
  ASSERT_EQ(resumed.exit_code, 0) << "after space was freed:\n" << resumed.output;
  EXPECT_EQ(stage.outputs(disk), stage.outputs(straight));
  EXPECT_EQ(Registry(registry).runs().back().status, "finished");
}

}  // namespace dcuprl::testing
