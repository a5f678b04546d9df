// What every executable shares on its command line (DESIGN.md, command-line contract) and the mapping of
// errors to exit statuses: 0 done, 1 failed, 2 bad usage or input, 130 interrupted.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/config.h"

namespace dcuprl {

struct CommonOptions {
  std::string config_path;
  std::string registry_path = "runs/registry.sqlite";
  int threads = 0;
  bool print_config = false;
  std::vector<std::string> overrides;
};

void add_common_options(CLI::App& app, CommonOptions& options, bool with_config = true);

// Loads --config (or an empty configuration), applies --set overrides and sets the thread budget.
Config load_config(const CommonOptions& options);

// A profile holds every stage's section (collect, depth, rl, evaluate) and the workflow's (pipeline): a
// stage reads its own section and the shared keys, and lets the other sections' keys pass.
void allow_other_sections(Config& config, const std::string& own_section);

// What a stage's outputs record as the configuration they ran with: every section but the workflow's
// (pipeline), so that what the workflow runs (worlds, seeds, data sizes) is no part of a model's identity.
std::string stage_config_json(const Config& config);

// Parses argv and runs body, turning exceptions into a message on stderr and an exit status.
int run_cli(CLI::App& app, int argc, char** argv, const std::function<void()>& body);

}  // namespace dcuprl
