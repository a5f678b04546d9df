#include "core/cli.h"

#include <cstdio>

#include <hdf5.h>

#include "core/build_info.h"
#include "core/error.h"
#include "core/signals.h"
#include "core/threads.h"

namespace dcuprl {

void add_common_options(CLI::App& app, CommonOptions& options, bool with_config) {
  if (with_config) app.add_option("--config", options.config_path, "YAML profile (assets/configs/*.yaml)");
  app.add_option("--registry", options.registry_path, "SQLite run registry")->capture_default_str();
  app.add_option("--threads", options.threads, "thread budget for the whole process (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));  // as the config's `threads`
  app.add_flag("--print-config", options.print_config, "print the resolved configuration and exit");
  app.add_option("--set", options.overrides, "override a config key, e.g. --set collect.length=200");
  // What the outputs record as created_by and the registry as git_rev: the workflow asks it of the binary.
  app.set_version_flag("--version", git_revision(), "print the git revision this executable was built from and exit");
}

void allow_other_sections(Config& config, const std::string& own_section) {
  for (const char* section : {"collect", "depth", "rl", "evaluate", "pipeline"}) {
    if (section != own_section) config.allow_subtree(section);
  }
  config.get<std::string>("profile", "custom");
}

std::string stage_config_json(const Config& config) { return config.resolved_json_without("pipeline"); }

Config load_config(const CommonOptions& options) {
  Config config = options.config_path.empty() ? Config() : Config::load_file(options.config_path);
  for (const std::string& assignment : options.overrides) config.set_override(assignment);
  const int from_config = config.get_in_range<int>("threads", 0, 0, 4096);  // read either way: the key is known even when the flag wins
  const int threads = options.threads > 0 ? options.threads : from_config;
  set_thread_budget(threads);
  return config;
}

int run_cli(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
  // HDF5 1.10 closes files left open at exit and crashes in it (SIGSEGV in H5F__close_cb) when one of them
  // failed a write (a full disk): without its exit handler a failed stage ends with its own error and exit
  // status. Every file the stages write is closed before a normal exit, and a failed one is removed.
  H5dont_atexit();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return static_cast<int>(ExitStatus::bad_input);
  }
  install_stop_handlers();
  try {
    body();
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: %s: %s\n", app.get_name().c_str(),
                 e.status() == ExitStatus::interrupted ? "interrupted" : "error", e.what());
    return static_cast<int>(e.status());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return static_cast<int>(ExitStatus::failed);
  }
}

}  // namespace dcuprl
