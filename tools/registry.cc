// registry: the run registry's maintenance. `fold` writes every record file's lines into the registry
// file (records mode, a network file system's: one writer, the workflow's report job or a user), `check`
// says which mode a registry is recorded in, what it holds and whether the file passes SQLite's check,
// `add-run` records a run from outside the stages (the workflow's own row) the way the stages record.
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "core/cli.h"
#include "core/error.h"
#include "core/registry.h"
#include "core/registry_records.h"

using namespace dcuprl;

namespace {

void print_contents(const Registry& reg) {
  std::map<std::string, std::map<std::string, int>> by_stage;
  for (const RunRecord& r : reg.runs()) ++by_stage[r.stage][r.status.empty() ? "?" : r.status];
  for (const auto& [stage, statuses] : by_stage) {
    std::printf("  %-16s", stage.c_str());
    for (const auto& [status, n] : statuses) std::printf(" %d %s", n, status.c_str());
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The run registry: fold its record files into it, or check it.", "registry");
  app.require_subcommand(1);
  std::string path = "runs/registry.sqlite";
  CLI::App* fold = app.add_subcommand("fold", "write every record file's lines into the registry file (records "
                                              "mode; twice is the same as once)");
  CLI::App* check = app.add_subcommand("check", "the mode, the runs by stage and status, the record lines not yet "
                                                "folded, and SQLite's integrity check of the file (exit 1 if not ok)");
  CLI::App* add_run = app.add_subcommand("add-run", "record a run that happened outside the stages (the workflow's "
                                                    "own row), whole");
  RunRecord run;
  run.status = "finished";
  add_run->add_option("--stage", run.stage, "the run's stage (e.g. pipeline)")->required();
  add_run->add_option("--name", run.name, "its name (e.g. the runs folder)")->required();
  add_run->add_option("--config-json", run.config_json, "its configuration, JSON")->capture_default_str();
  add_run->add_option("--git-rev", run.git_rev, "the revision it ran")->capture_default_str();
  add_run->add_option("--host", run.host, "the host it ran on")->capture_default_str();
  add_run->add_option("--started", run.started_at, "when it started, ISO 8601 UTC")->required();
  add_run->add_option("--finished", run.finished_at, "when it ended, ISO 8601 UTC")->required();
  add_run->add_option("--status", run.status, "how it ended")->capture_default_str()->check(
      CLI::IsMember({"finished", "failed", "interrupted"}));
  for (CLI::App* sub : {fold, check, add_run}) {
    sub->add_option("--registry", path, "the registry file")->capture_default_str();
  }
  return run_cli(app, argc, argv, [&] {
    if (add_run->parsed()) {
      if (!run.config_json.empty() && !nlohmann::json::accept(run.config_json)) {
        throw InputError("--config-json: not JSON: " + run.config_json);
      }
      Registry reg(path);
      std::printf("%s: run %lld (%s %s) recorded\n", path.c_str(), static_cast<long long>(reg.add_completed_run(run)),
                  run.stage.c_str(), run.name.c_str());
      return;
    }
    if (!std::filesystem::exists(path) && !std::filesystem::exists(registry_records_dir(path))) {
      throw InputError(path + ": no run registry here (neither the file nor its records " + registry_records_dir(path) + ")");
    }
    if (fold->parsed()) {
      Registry reg(path);
      if (reg.mode() == RegistryMode::direct) {
        std::printf("%s: recorded directly (no record files): nothing to fold\n", path.c_str());
        return;
      }
      const FoldSummary s = reg.fold_into_file();
      std::printf("%s: folded %lld lines of %lld record files; %lld runs\n", path.c_str(),
                  static_cast<long long>(s.lines_folded), static_cast<long long>(s.record_files),
                  static_cast<long long>(s.runs));
      return;
    }
    const Registry reg(path);
    std::printf("%s: %s mode, schema v%d, %zu runs, %lld record lines not yet in the file\n", path.c_str(),
                reg.mode() == RegistryMode::records ? "records" : "direct", reg.schema_version(), reg.runs().size(),
                static_cast<long long>(reg.unfolded_lines()));
    print_contents(reg);
    const std::string integrity = reg.query("PRAGMA integrity_check;").at(0).at(0);
    std::printf("  integrity_check: %s\n", integrity.c_str());
    if (integrity != "ok") throw RunError(path + ": integrity_check: " + integrity);
  });
}
